/* A parametric stochastic tree with random angles (benchmark and turtle tests) */
#define r 0.85
angle increment: 30
lsystem: 1
seed: 7
derivation length: 12
axiom: !(1)A(1,1)
A(l,w) --> --> !(w)F(l)[-(nran(30,5))A(l*0.6,w*0.5)]A(l*r,w*0.8) : 1
endlsystem
