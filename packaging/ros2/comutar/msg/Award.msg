# The outcome of a round, to everyone: members start, others release what they held.

int32 SINGLE_TASK=0
int32 JOINT=1

string auction_id
string auctioneer
int32 round  # (RoundKind: SINGLE_TASK, JOINT)
TaskAward[] awards  # one per task of the round
float64 holder_lease  # s of wall clock a holding is good for from its answer; 0: no leases
