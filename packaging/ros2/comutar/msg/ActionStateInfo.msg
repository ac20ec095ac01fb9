string instance
string state  # idle, active, failed
