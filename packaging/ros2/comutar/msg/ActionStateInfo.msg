string instance
string state  # idle, active, failed
InputLink[] inputs
