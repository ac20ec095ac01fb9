# Twice a second from every robot, per task it runs members of (`task_id` empty: it runs
# none, and says only what is active).

string robot
uint32 seq  # the robot's count of its reports: what a ProgressAck names
string task_id
string auction_id  # the round whose coalition it reports on
string lead  # the instance accomplishing the task; empty on a helper
float64 progress  # of the lead, in [0, 1]; -1 on a helper
string remaining_json  # what is left of the task if the lead gives up
string[] failed  # members on the robot that failed, with why
string[] active  # every active instance of the robot
MotionWindow window
MotionState motion
