# A producer's answer on rt/comutar/query_answers.

string query_id
string producer  # robot id
string instance  # action instance whose database answers
string topic  # where its samples are published
string type_name  # information type name
bool accepted
string reason  # why not, when refused
float64 rate_hz  # the database's production rate
float64 cost
