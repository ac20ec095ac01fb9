string task_id
string bidder  # empty: nobody won the task
string instance
float64 cost
string[] members
bool held
