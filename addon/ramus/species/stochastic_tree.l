/* Stochastic monopodial tree: ABOP 2.6 with random divergence, branching angles and lengths
   (the "RL-system" random functions), so every seed grows a different tree of one species. */
#define r1 0.9
#define r2 0.65
#define wr 0.707
width scale: 0.018
seed: 3
derivation length: 10
axiom: A(1,10)
A(l,w) --> !(w)F(l)[&(uniform(35,55))B(l*r2,w*wr)]/(nran(137.5,12))A(l*uniform(0.85,0.95),w*wr)
B(l,w) --> !(w)F(l)[-(uniform(30,60))$C(l*r2,w*wr)]C(l*r1*uniform(0.9,1.05),w*wr)
C(l,w) --> !(w)F(l)[+(uniform(30,60))$B(l*r2,w*wr)]B(l*r1*uniform(0.9,1.05),w*wr)
endlsystem
