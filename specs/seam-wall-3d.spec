# A slanted wall in space cut in two pieces that touch exactly: the pieces'
# cut rows are exact negations, so together they cover the seam (no box on
# it lies inside one piece alone). The wall blocks the goal.
# expect: UNREALIZABLE
system { dims 3  order 1  input box [-1, 1]^3  period 0.05 }
workspace box [-10, 10]^3
region goal_0 = box [5, 7]^3
obstacle wall_a = polytope { [1, 0.5, 0.25] <= 3; [-1, -0.5, -0.25] <= -1; [0, 1, -0.3] <= 0.7; [0, -1, 0] <= 11; [0, 0, 1] <= 11; [0, 0, -1] <= 11 }
obstacle wall_b = polytope { [1, 0.5, 0.25] <= 3; [-1, -0.5, -0.25] <= -1; [0, -1, 0.3] <= -0.7; [0, 1, 0] <= 11; [0, 0, 1] <= 11; [0, 0, -1] <= 11 }
init [-5, -5, -5]
spec G F goal_0
