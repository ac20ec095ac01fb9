int32 PENDING=0
int32 ANNOUNCED=1
int32 RUNNING=2
int32 COMPLETED=3
int32 FAILED=4
int32 CANCELLED=5

string task_id  # the key on the wire (@key in the IDL: one instance per task); a .msg cannot say so, see docs/ros2.md
string task_kind
string params_json
float64 at
float64 submitted  # mission time it was stored
int32 state  # (TaskState: PENDING, ANNOUNCED, RUNNING, COMPLETED, FAILED, CANCELLED)
string lead  # "<robot>/<instance>" accomplishing it; empty when nobody holds it
string[] coalition
string round  # the auction round that formed the coalition
float64 cost  # the coalition's bid
float64 progress  # in [0, 1]
uint32 allocations
string[] gave_up  # robots that gave it up (they do not bid for it again)
string reason  # why it failed, was cancelled, or was last re-auctioned
string dispatcher
float64 updated  # mission time of the last step
TaskStep[] history  # the newest steps, oldest first (the store keeps them all)
