# A round open for bids for `deadline` seconds.

int32 SINGLE_TASK=0
int32 JOINT=1

string auction_id  # one round: "<auctioneer>/<n>"
string auctioneer
int32 round  # (RoundKind: SINGLE_TASK, JOINT)
float64 deadline  # seconds after sending
string[] excluded  # robots not asked
AnnouncedTask[] tasks  # one for a SINGLE_TASK round
