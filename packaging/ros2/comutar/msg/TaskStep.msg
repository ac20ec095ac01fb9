int32 PENDING=0
int32 ANNOUNCED=1
int32 RUNNING=2
int32 COMPLETED=3
int32 FAILED=4
int32 CANCELLED=5

float64 t  # mission time
string what  # submitted, announced, allocated, running, progress, failed, given up, cancelled, completed
int32 state  # after the step (TaskState: PENDING, ANNOUNCED, RUNNING, COMPLETED, FAILED, CANCELLED)
string detail
