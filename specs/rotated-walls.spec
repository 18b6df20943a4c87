# A wall turned by 30 degrees cuts the workspace in two. It is built of two
# pieces that touch along a shared edge (the same line, written once with
# each sign), so no gap opens between them: the far side cannot be reached.
# Change the -1 of `east` to -1.01 and a gap of 0.01 opens (REALIZABLE).
# expect: UNREALIZABLE
system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [-10, 10]^2
region near = box [-9, -8]^2
region far = box [8, 9]^2
obstacle west = polytope { [0.8660254037844386, 0.5] <= 0.5; [-0.8660254037844386, -0.5] <= 0; [-0.5, 0.8660254037844386] <= 1; [0.5, -0.8660254037844386] <= 30 }
obstacle east = polytope { [0.8660254037844386, 0.5] <= 0.5; [-0.8660254037844386, -0.5] <= 0; [0.5, -0.8660254037844386] <= -1; [-0.5, 0.8660254037844386] <= 30 }
init [-5, -5]
spec G F near & G F far
