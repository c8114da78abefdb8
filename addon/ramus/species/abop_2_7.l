/* Sympodial tree, Aono and Kunii's model: ABOP figure 2.7b. Every apex splits in two. */
#define r1 0.9
#define r2 0.7
#define a1 10
#define a2 60
#define wr 0.707
width scale: 0.02
derivation length: 10
axiom: A(1,10)
A(l,w) --> !(w)F(l)[&(a1)B(l*r1,w*wr)]/(180)[&(a2)B(l*r2,w*wr)]
B(l,w) --> !(w)F(l)[+(a1)$B(l*r1,w*wr)][-(a2)$B(l*r2,w*wr)]
endlsystem
