// Private representation of a parsed grammar: productions and compiled expressions.
#pragma once

#include "ramus/lsystem.hpp"
#include "ramus/view.hpp"

#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace ramus::detail {

inline constexpr SymbolId no_symbol = std::numeric_limits<SymbolId>::max();

// Bytecode of an expression: a flat array of instructions over a stack of doubles.
enum class Op : std::uint8_t {
    constant,    // push constants[arg]
    load,        // push slots[arg]
    neg,         // a -> -a
    logical_not, // a -> !a
    add,         // a b -> a+b
    sub,
    mul,
    div,
    pow,
    lt,
    le,
    gt,
    ge,
    eq,
    ne,
    to_bool,       // a -> (a != 0)
    jump,          // pc = arg
    jump_if_false, // pop a; if a == 0: pc = arg
    and_jump,      // if top == 0: top = 0, pc = arg; else pop
    or_jump,       // if top != 0: top = 1, pc = arg; else pop
    call1,         // a -> f(a), f = Function(arg)
    call2,         // a b -> f(a, b)
    // Statement blocks only (docs/grammar.md "Statements"); expressions never emit these, so a
    // production without blocks runs exactly the code it ran before blocks existed.
    store,         // pop a; slots[arg] = a (a parameter or a local of the production)
    load_global,   // push globals[arg]
    store_global,  // pop a; globals[arg] = a
    pop,           // drop the top
    loop,          // pc = arg (backwards), charging the instructions jumped over to the budget
    check_index,   // a -> trunc(a), or a run-time error unless 0 <= a < size (sites[arg])
    load_element,  // i -> globals[arg + i]
    store_element, // i a -> ; globals[arg + i] = a
    rem,           // a b -> fmod(a, b) (`%` inside blocks)
    print,         // pops formats[arg].arguments values; prints them (rate-limited)
    srand,         // pop a; restart the random stream with seed a
    stop,          // pop a; when a != 0, the derivation ends after this step
};

enum class Function : std::uint8_t {
    sin,
    cos,
    tan,
    asin,
    acos,
    atan,
    sqrt,
    exp,
    log,
    floor,
    ceil,
    trunc,
    abs,
    sign, // one argument
    atan2,
    min,
    max, // two arguments
    ran,
    nran,
    uniform,       // random
    view_function, // func(n, x): function n of the view file at x (evaluating_view)
    view_curve_x,
    view_curve_y,
    view_curve_z, // curveX/Y/Z(n, t): curve n of the view file at t of its length
};

struct Instruction {
    Op op;
    std::uint32_t arg;
};

// One compiled expression. Constant and single-parameter expressions skip the interpreter.
struct Expression {
    // statements: code with statement instructions (a block, or reading globals or arrays)
    enum class Kind : std::uint8_t { constant, slot, code, statements };
    Kind kind = Kind::constant;
    double value = 0.0;      // Kind::constant
    std::uint32_t slot = 0;  // Kind::slot
    std::uint32_t first = 0; // Kind::code, statements: instructions [first, first + count)
    std::uint32_t count = 0;
    std::uint32_t stack = 0; // deepest stack the code needs
    bool random = false;     // draws from the random stream
};

// A predecessor or context module: symbol and number of formal parameters, bound to slots
// [first_slot, first_slot + arity).
struct PatternModule {
    SymbolId symbol = 0;
    std::uint32_t arity = 0;
    std::uint32_t first_slot = 0;
};

struct SuccessorModule {
    SymbolId symbol = 0;
    std::uint32_t first_param = 0; // index into Production::successor_params
    std::uint32_t count = 0;
};

struct Production {
    std::vector<PatternModule> left;   // in source order
    std::vector<PatternModule> strict; // at least one module
    std::vector<PatternModule> right;
    bool right_has_brackets = false;
    std::int32_t condition = -1;   // expression id, -1 when absent
    std::int32_t probability = -1; // expression id, -1 when absent (weight 1)
    std::vector<SuccessorModule> successor;
    std::vector<std::uint32_t> successor_params; // expression ids
    std::uint32_t slot_count = 0;                // parameters, then the block's locals
    std::uint32_t first_local = 0; // locals are slots [first_local, slot_count), zero at each try
    std::int32_t pre_block = -1;   // expression id of `{...}` before the condition, -1 if none
    std::int32_t post_block = -1;  // expression id of `{...}` after the condition, -1 if none
    std::uint32_t successor_param_total = 0;
    int line = 0;
    bool context_free() const { return left.empty() && right.empty(); }
};

// One table of productions (the L-system proper, the homomorphism or the decomposition),
// indexed by the symbol of the first strict-predecessor module.
struct ProductionSet {
    std::vector<Production> productions;
    std::uint32_t max_depth = 1;            // `maximum depth:` (homomorphism/decomposition)
    std::vector<std::uint32_t> index_first; // per symbol: first entry in index_list
    std::vector<std::uint32_t> index_count; // per symbol: number of productions
    std::vector<std::uint32_t> index_list;  // production ids, file order within a symbol
    // Per symbol, the exact successor length when that is known without evaluating anything
    // (one context-free, unconditional production of that arity, or none: 1), else -1.
    std::vector<std::int32_t> certain_length;
    std::vector<std::uint32_t> certain_arity;
    std::uint32_t max_candidates = 0;
    bool has_context = false;
    bool empty() const { return productions.empty(); }
};

// The axiom as parsed: modules with constant expressions, evaluated when derivation starts.
struct AxiomModule {
    SymbolId symbol = 0;
    std::vector<std::uint32_t> params; // expression ids
};

// A place in the source that a run-time error names (array bounds), with what it checks.
struct RuntimeSite {
    Diagnostic where; // file, line, column and source line; the message is filled when it fails
    std::string array;
    std::uint32_t size = 0; // the dimension's extent
};

// A `printf` format, checked when parsed: the text between conversions and the conversions.
struct PrintFormat {
    std::string text;            // C format with only numeric conversions (%d %g %f %e %x...)
    std::uint32_t arguments = 0; // values popped
};

// The statement blocks of the L-system (cpfg's Start:, End:, StartEach:, EndEach:) and its
// global variables and arrays; -1 when a block is absent.
struct Blocks {
    std::int32_t start = -1, end = -1, start_each = -1, end_each = -1;
    std::vector<double> initial_globals; // variables, then array elements, as `Define:` leaves them
    std::vector<RuntimeSite> sites;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> block_sites; // block expression, its `{`
    std::vector<PrintFormat> formats;
    bool any = false; // some production or L-system block has statements
};

struct GrammarData {
    std::string filename;
    SymbolTable symbols;
    TurtleSettings turtle;
    Word axiom; // evaluated with the default random stream
    std::vector<AxiomModule> axiom_source;
    bool axiom_random = false;  // draws numbers: evaluated again by derive
    bool axiom_globals = false; // reads global variables: evaluated by derive after `Start:`
    std::uint32_t derivation_length = 0;
    std::optional<std::uint64_t> seed;
    bool stochastic = false;

    std::vector<Instruction> code;
    std::vector<double> constants;
    std::vector<Expression> expressions;
    std::uint32_t max_stack = 1;
    std::uint32_t max_slots = 0;

    ProductionSet main, homomorphism, decomposition;
    Blocks blocks;

    std::shared_ptr<const View> view; // SourceOptions::view (its functions are func()'s)

    std::vector<std::uint8_t> context_skip; // per symbol: ignored by context matching
    SymbolId open = no_symbol, close = no_symbol, cut = no_symbol;
};

// Ramus' default seed when a grammar is stochastic but has no `seed:` (docs/grammar.md).
inline constexpr std::uint64_t default_seed = 1;

} // namespace ramus::detail
