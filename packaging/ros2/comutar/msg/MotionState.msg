# How the robot's motion control fares: conflicts resolved so far, why it was last told to
# stop, and for how long it has not got anywhere while an action asks it to move.

uint32 stalls  # actions stalled by a position conflict, since the robot started
string stopped  # why the last command was a stop; empty when it drove
float64 still_for  # s within 0.1 m of one spot while asked to move; 0 while it moves
string still_because
