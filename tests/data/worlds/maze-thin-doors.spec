# A 2x3 maze whose doors are 1e-3 wide (issue 10): realizable, and synth must verify.
system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [0, 3] x [0, 2]
region kitchen = box [0.1, 0.9] x [0.1, 0.9]
region office = box [2.1, 2.9] x [1.1, 1.9]
# horizontal wall between the rows, a door 1e-3 wide in each column
obstacle h1a = box [0, 0.4995] x [0.95, 1.05]
obstacle h1b = box [0.5005, 1.4995] x [0.95, 1.05]
obstacle h1c = box [1.5005, 2.4995] x [0.95, 1.05]
obstacle h1d = box [2.5005, 3] x [0.95, 1.05]
# vertical walls between the columns, a door 1e-3 wide in each row
obstacle v1a = box [0.95, 1.05] x [0, 0.4995]
obstacle v1b = box [0.95, 1.05] x [0.5005, 0.95]
obstacle v1c = box [0.95, 1.05] x [1.05, 1.4995]
obstacle v1d = box [0.95, 1.05] x [1.5005, 2]
obstacle v2a = box [1.95, 2.05] x [0, 0.4995]
obstacle v2b = box [1.95, 2.05] x [0.5005, 0.95]
obstacle v2c = box [1.95, 2.05] x [1.05, 1.4995]
obstacle v2d = box [1.95, 2.05] x [1.5005, 2]
init [1.5, 1.5]
spec G (kitchen -> F office) & F kitchen
