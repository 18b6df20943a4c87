# The benchmark's timed-reach form: reach each goal by its deadline (seconds
# from the start of the run), earliest deadline first, and never the hazard
# in the first 10 s; then patrol home forever.
# expect: REALIZABLE
system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [-10, 10]^2
region home   = box [-1, 1]^2
region goal_0 = box [4, 6] x [-2, 0]
region goal_1 = box [-6, -4] x [4, 6]
region hazard = box [-3, -2] x [-10, 10]
obstacle wall = box [1, 2] x [1, 10]
init [0, 0]
spec G F home & F[0, 25] goal_0 & F[0, 40] goal_1 & G[0, 10] !hazard
