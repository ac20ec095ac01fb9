# A robot building a chain asks for a producer of `type_name`, `depth` levels below the
# announcement, answered within `deadline` seconds.

string request_id  # "<requester>/q<n>"
string requester
string auction_id
string task_id
int32 depth
float64 deadline
string type_name  # the information type wanted
string from_action  # the action whose input it feeds
