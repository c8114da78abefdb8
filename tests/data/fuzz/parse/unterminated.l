axiom: A(1
/* unterminated comment
A(x) : x > --> B(
