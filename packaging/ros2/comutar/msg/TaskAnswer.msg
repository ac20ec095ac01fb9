# A robot's answer for one task of a round.

int32 BID=0
int32 REFUSAL=1

string task_id
int32 answer  # (AnswerKind: BID, REFUSAL)
string instance  # BID: the action that leads the coalition
float64 cost
string[] members  # BID: the coalition, "<robot>/<instance>"
bool held  # BID: false for an alternative quoted in a joint round
string reason  # REFUSAL: why not
