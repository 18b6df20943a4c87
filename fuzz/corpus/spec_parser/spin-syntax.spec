# The same kind of task written in SPIN's syntax.
# expect: REALIZABLE
system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [-10, 10]^2
region a = box [-8, -6]^2
region b = box [6, 8]^2
obstacle o = box [-1, 1]^2
init [5, -5]
spec [] !o && []<> a && []<> b && (!b V !o)
