/* Ternary tree bent by tropism: ABOP figure 2.8a (lengths divided by 100). Every step the
   segments grow by lr and the widths by vr, so the oldest wood is the thickest. */
#define d1 94.74
#define d2 132.63
#define a 18.95
#define lr 1.109
#define vr 1.732
width scale: 0.02
tropism: T: 0 0 -1 E: 0.22
derivation length: 6
axiom: !(1)F(2)/(45)A
A --> !(vr)F(0.5)[&(a)F(0.5)A]/(d1)[&(a)F(0.5)A]/(d2)[&(a)F(0.5)A]
F(l) --> F(l*lr)
!(w) --> !(w*vr)
endlsystem
