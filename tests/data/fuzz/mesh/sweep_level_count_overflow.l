/* A parametric üüüüüüüüüüüüüüüüüüüüüüüüüüüüüüüüüüüstochastic tree with random angles (benchmark and turtle tests) */
#define r 1.85
angle increment: 30
lsystem: 1
seed: 7
derivation length: 12
axiom: !(1)A(1,1)
A(l,w) --> !(w)F(l)[+(uniform(20,40))/(137.5)A(l*0.7,w*0.6)]/(137.5)A(l*r,w*0.8) : 2
A(l,w) --> !(w)F(l)/(90)A(l*r,w*0.8) : 1
A(l,w) --> !(w)F(l)[F(nran(30,5))A(l*1.6,w*0.5)]A(l*r,w*0.8)ÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ : 9
endlsystem
