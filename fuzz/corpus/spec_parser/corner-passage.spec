# Two wall blocks that meet only at the point (0, 0). Closed boxes seal the
# corner, so the pocket on the far side cannot be reached.
# expect: UNREALIZABLE
system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [-10, 10]^2
region pocket = box [5, 9]^2
obstacle wall_a = box [-10, 0] x [0, 0.5]
obstacle wall_b = box [0, 0.5] x [0, 10]
obstacle wall_c = box [0, 10] x [-0.5, 0]
init [5, -5]
spec F pocket & G F pocket
