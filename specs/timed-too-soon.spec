# A deadline below the physical bound: from rest with |u| <= 1 and two
# integrators, an axis moves at most t^2 / 2 by time t, so goal, 8 away
# along x, cannot be reached in 3 s (the bound is 4 s). check proves it
# with the reach box, and verify re-checks the proof.
# expect: UNREALIZABLE
system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [-10, 10]^2
region goal = box [8, 9] x [-1, 1]
init [0, 0]
spec F[0, 3] goal
