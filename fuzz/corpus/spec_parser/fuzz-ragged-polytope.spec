/s [-10, 10]^2
obs[-1, 0, 0] <= 1 }
ibox [-1, 1]^2 x [-10, 10]^2
obstacle e box [-1 = polytope { [1, 0]yste]^2
obstacle g = polytope { [1, $0] <= 1; [-1, 0] <= -2; [0,]yste]^2
obstacle g = polytope { [ 1] <= 1; [0, -1] <= 1 }
init Ketacle o orksegion t = bo
spec G F G F s]^2
region t = bo
obstacle o = polytope { [1, 0]yste]^2
obstacle g = polytope { [1, 0] <= 1; [-1, 0] <= -2; [0, 1] <= 1; [0, -1] <= 1 }
init Ketacle o orkspace box [-0 o = polytopeit Ketacle o orkspace box [-0 o = polytope { [1,  { [1, 0]yste]^2
obstacle g = polytope { [1, 0] <= 1; [-1, 0] <= -2; [0, 1] <= 1; [0, -1] <= 1 }
init Ke0l ] { [1,  { [1, 0]yste]^2
obstacle g = polytope { [1, 0] <= 1; [-0, 0] <= -2; [0, 1] <= 1; [0, -1] <= 1 }
init Ke0l ]
