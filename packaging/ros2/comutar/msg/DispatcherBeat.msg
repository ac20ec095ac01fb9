# Every dispatcher, five times a second: which one is active (it alone answers requests and
# supervises; standbys follow its table into their own stores and take over when it falls
# silent for `lease`).

string dispatcher
bool active
int32 priority  # among standbys, the highest takes over; ties: the smaller name
float64 lease  # s of silence after which it counts as gone
float64 epoch  # unix s of its mission time 0: a standby's store adopts it
