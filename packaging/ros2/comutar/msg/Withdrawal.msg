# The task is over or given up: every robot releases what it holds for it.

string task_id
string auctioneer
string auction_id  # the round withdrawn (a newer award of the task stays); empty: any
