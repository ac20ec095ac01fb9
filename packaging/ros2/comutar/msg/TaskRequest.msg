int32 SUBMIT=0
int32 CANCEL=1
int32 LIST=2

string request_id  # unique per requester: "<requester>/<n>"; a request sent again is answered again
string requester
int32 op  # (TaskOp: SUBMIT, CANCEL, LIST)
string task_id  # SUBMIT: empty lets the dispatcher name it; CANCEL: the task
string task_kind  # SUBMIT
string params_json  # SUBMIT: the task's parameters, a JSON object
float64 at  # SUBMIT: mission time to insert it at (s; earlier: at once)
