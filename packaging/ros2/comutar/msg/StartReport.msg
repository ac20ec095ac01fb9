# A coalition robot's answer to an award, to its auctioneer.

int32 SINGLE_TASK=0
int32 JOINT=1

string recipient  # the auctioneer
string robot
string auction_id
int32 round  # (RoundKind: SINGLE_TASK, JOINT)
TaskStart[] tasks  # each task of the award the robot is in the coalition of
