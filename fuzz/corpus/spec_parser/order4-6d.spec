# A fourth-order chain in six dimensions.
# expect: REALIZABLE
system { dims 6  order 4  input box [-1, 1]^6  period 0.05 }
workspace box [-10, 10]^6
region goal_0 = box [5, 7]^6
region goal_1 = box [-7, -5] x [5, 7] x [-1, 1]^4
obstacle block = box [1, 3]^6
init [0, 0, 0, 0, 0, 0]
spec G !block & G F goal_0 & G F goal_1
