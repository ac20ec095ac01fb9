# An offer the requester does not take: its producer gives back what it holds.

string recipient  # the producer
string requester
string task_id
string instance  # the offered action
