# The supervising auctioneer heard report `seq` on a task it has this robot's coalition run:
# the robot's holding is good for `lease` seconds (wall clock) from when it sent that report.
# A holder that hears no such acknowledgement for that long lets the task go (it may be cut
# off, and the task be another robot's), and the auctioneer re-awards nothing before.

string recipient
string auctioneer
string task_id
string auction_id
uint32 seq
float64 lease
