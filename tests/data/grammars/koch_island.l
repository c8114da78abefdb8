/* ABOP Fig. 1.7b: quadratic Koch island, n=2 shown in the book, delta=90 */
angle increment: 90
lsystem: 1
derivation length: 2
axiom: F-F-F-F
F --> F-F+F+FF-F-F+F
endlsystem
