string instance
string state  # idle, active, stalled (left out of motion this tick), failed
InputLink[] inputs
