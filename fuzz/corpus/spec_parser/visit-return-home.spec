# Visit each goal, then return to the origin and stay there.
# expect: REALIZABLE
system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [-10, 10]^2
region home = box [-0.5, 0.5]^2
region goal_0 = box [6, 8] x [-1, 1]
region goal_1 = box [-1, 1] x [6, 8]
obstacle pillar = box [3, 4] x [3, 4]
init [0, 0]
spec G !pillar & F goal_0 & F goal_1 & F G home
