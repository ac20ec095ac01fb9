# A producer's answer to a request, to the requester. An offer is held tentatively until
# it is taken in an award or released.

int32 OFFERED=0
int32 DECLINED=1

string recipient  # the requester
string producer
string request_id
string auction_id
string task_id
int32 answer  # (OfferKind: OFFERED, DECLINED)
string instance  # OFFERED: the producing action, its output `port` on `topic`
string port
string type_name
string topic
float64 cost
string[] members  # the producer's own chain
string reason  # DECLINED: why not
