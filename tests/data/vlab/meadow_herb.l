/* meadow_herb.l: a herb written the way vlab's cpfg users write their models, with every part of
 * the language Ramus reads from them at once:
 *   - the C preprocessor: constants, a function-like macro over the view file's function, a
 *     macro holding a random call (textual: each use draws anew), #ifdef and a continued line;
 *   - statement blocks before a condition and after it, globals, a Define: array, Start:,
 *     StartEach:, EndEach: and End:, printf (Blender: the Info log) and stop;
 *   - a query module: ?P tells the apex its height after each step;
 *   - the view file meadow_herb.v beside it (found on its own): angle, widths, colours,
 *     tropism, the leaf surface and the width function (leaf.s and taper.func, shared with
 *     ../view/herb.l);
 *   - continuation lines: a newline followed by a tab continues a production.
 * The stem grows an internode and a leaf a step until its apex is TOP units up or has made
 * MAX_NODES internodes, then ends in a flower; a side shoot does the same. */
#define MAX_NODES 10
#define TOP 6
#define WIDTH(t) (0.5 * func(1, t))            /* the view file's taper, scaled */
#define LEAF_TILT nran(50, 4)                  /* a new angle at every use */
/* colour indices of Ramus' default palette (cpfg would read them from the view's colour map) */
#define LEAF_GREEN 128
#define PETAL_RED 148
#define CENTRE 158
#define INTERNODE(i) (0.7 + 0.5 * exp(-0.3 * (i)))
#ifdef TOP
#define PETALS 5
#else
#define PETALS 3
#endif
#define PETAL \
	[ ;(PETAL_RED) &(70) ~p(0.45) ]

Lsystem: 1
derivation length: 14
Define: { array divergence[3] = {137.5, 137.5, 150}; }
Start: { internodes = 0; leaves = 0; flowers = 0; height = 0; }
StartEach: { grew = 0; }
EndEach: { if (flowers > 0 && grew == 0) stop(1); }
End: { printf("meadow herb: %d internodes, %d leaves, %d flowers, %.1f units tall\n",
	internodes, leaves, flowers, height); }

Axiom: !(WIDTH(0)) ?P(0,0,0) A(0)

/* The apex. The block before the condition computes what the condition reads (the room left
 * above the apex, from the query's height); the block after it runs only for the production
 * applied, and counts what it makes. The third internode also starts a side shoot. */
?P(x,y,z) < A(i) : i == 3 { internodes += 1; leaves += 1; grew = 1; } -->
	!(WIDTH(i / MAX_NODES)) F(INTERNODE(i)) [ ;(LEAF_GREEN) &(LEAF_TILT) ~L(0.7) ]
	[ +(45) !(WIDTH(0.45)) ?P(0,0,0) A(6) ] /(divergence[0]) ?P(0,0,0) A(i + 1)
?P(x,y,z) < A(i) : { room = TOP - z; } room > 0 && i < MAX_NODES
	{ internodes += 1; leaves += 1; grew = 1; } -->
	!(WIDTH(i / MAX_NODES)) F(INTERNODE(i)) [ ;(LEAF_GREEN) &(LEAF_TILT) ~L(0.7) ]
	/(divergence[i - 3 * floor(i / 3)]) ?P(0,0,0) A(i + 1)
?P(x,y,z) < A(i) : * { flowers += 1; grew = 1; if (z > height) height = z; } -->
	!(WIDTH(1)) F(0.3) ;(CENTRE) @O(0.12) PETAL /(360 / PETALS) PETAL /(360 / PETALS) PETAL /(360 / PETALS) PETAL /(360 / PETALS) PETAL

endlsystem
