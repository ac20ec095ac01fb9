# A robot's answer to an announcement, to its auctioneer.

int32 SINGLE_TASK=0
int32 JOINT=1

string recipient  # the auctioneer
string bidder
string auction_id
int32 round  # (RoundKind: SINGLE_TASK, JOINT)
TaskAnswer[] answers  # one per task of the round
