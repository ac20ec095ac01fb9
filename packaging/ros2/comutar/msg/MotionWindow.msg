# The robot's last dynamic window (Fig. 8): candidates sampled, left out by the position
# region, blocked by obstacles, refused by velocity constraints, and admissible.

uint32 sampled
uint32 outside
uint32 blocked
uint32 refused
uint32 admissible
