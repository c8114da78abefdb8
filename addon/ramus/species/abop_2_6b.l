/* Monopodial tree, Honda's model: ABOP (Prusinkiewicz & Lindenmayer 1990) figure 2.6b.
   r1, r2: contraction of the trunk and of the branches; a0, a2: branching angles;
   d: divergence angle; wr: width decrease rate. */
#define r1 0.9
#define r2 0.9
#define a0 45
#define a2 45
#define d 137.5
#define wr 0.707
width scale: 0.018
derivation length: 10
axiom: A(1,10)
A(l,w) --> !(w)F(l)[&(a0)B(l*r2,w*wr)]/(d)A(l*r1,w*wr)
B(l,w) --> !(w)F(l)[-(a2)$C(l*r2,w*wr)]C(l*r1,w*wr)
C(l,w) --> !(w)F(l)[+(a2)$B(l*r2,w*wr)]B(l*r1,w*wr)
endlsystem
