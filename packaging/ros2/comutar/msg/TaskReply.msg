string recipient  # the requester
string dispatcher
string request_id
bool accepted  # SUBMIT: stored; CANCEL: cancelled
string task_id
string error  # why not: "/tasks/0/params/goal_x: ..." for a bad task
uint32 tasks  # LIST: how many tasks the table holds
float64 now  # the dispatcher's mission time
