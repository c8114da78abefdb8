// Evaluation of compiled expressions: an explicit stack, no recursion.
#pragma once

#include "lsystem/grammar_data.hpp"
#include "lsystem/random.hpp"

#include <cmath>
#include <cstdint>
#include <string>

namespace ramus::detail {

// What statement blocks change while a word is rewritten: the global variables and arrays, the
// instruction budget, the random stream (srand) and the stop flag. One per derivation
// (rewriter.cpp defines the cold paths).
struct BlockState {
    double* globals = nullptr;
    std::uint64_t budget = 0; // instructions left to loops (--max-block-instructions)
    bool stop = false;
    std::int32_t running = -1; // the block being run (an expression id), for the budget's message
    const GrammarData* grammar = nullptr;
    Random* random = nullptr;
    std::uint64_t budget_limit = 0;
    void (*console)(void* context, const std::string& line) = nullptr;
    void* console_context = nullptr;
    std::uint64_t printed = 0, suppressed = 0, print_limit = 0;
    std::string pending; // printed text not yet ended by a newline

    [[noreturn]] void out_of_budget() const;
    [[noreturn]] void out_of_bounds(std::uint32_t site, double index) const;
    void print(std::uint32_t format, const double* values);
    void reseed(double seed);
    void finish(); // prints the unfinished line and how many lines the limit held back

private:
    void emit_line();
};

inline constexpr double degrees_per_radian = 57.295779513082320876798154814105;
inline constexpr double radians_per_degree = 0.017453292519943295769236907684886;

// cpfg's func(n, x): function n (from 1) of `view` at x, 0 when there is none.
double view_function_value(const View* view, double n, double x);

// func(n, x) for the view of the evaluation running on this thread (ViewScope); out of line and
// cold, so that the interpreter inlined into the rewriter changes as little as it can.
[[gnu::noinline, gnu::cold]] double evaluating_view_function(double n, double x);

// cpfg's curveX/Y/Z(n, t): coordinate `axis` (0 x, 1 y, 2 z) of curve n (from 1) of `view` at
// the fraction t of its length, 0 when there is none.
double view_curve_value(const View* view, int axis, double n, double t);

// curveX/Y/Z for the view of the evaluation running on this thread; cold, as func().
[[gnu::noinline, gnu::cold]] double evaluating_view_curve(int axis, double n, double t);

// Sets the view of func() for the evaluations on this thread while it lives: derive(),
// drawn_word() and the parser's axiom. A thread-local rather than a parameter of run_code: the
// parameter made every expression dearer (about 4 % of a derivation without func, bench_derive
// under callgrind).
class ViewScope {
public:
    explicit ViewScope(const GrammarData& g);
    ~ViewScope();
    ViewScope(const ViewScope&) = delete;
    ViewScope& operator=(const ViewScope&) = delete;

private:
    const View* saved_;
};

// Applies a function; `random` is needed only for ran / nran / uniform.
inline double apply_function(Function f, double a, double b, Random* random) {
    switch (f) {
    case Function::sin:
        return std::sin(a * radians_per_degree);
    case Function::cos:
        return std::cos(a * radians_per_degree);
    case Function::tan:
        return std::tan(a * radians_per_degree);
    case Function::asin:
        return std::asin(a) * degrees_per_radian;
    case Function::acos:
        return std::acos(a) * degrees_per_radian;
    case Function::atan:
        return std::atan(a) * degrees_per_radian;
    case Function::sqrt:
        return std::sqrt(a);
    case Function::exp:
        return std::exp(a);
    case Function::log:
        return std::log(a);
    case Function::floor:
        return std::floor(a);
    case Function::ceil:
        return std::ceil(a);
    case Function::trunc:
        return std::trunc(a);
    case Function::abs:
        return std::fabs(a);
    case Function::sign:
        return a > 0 ? 1.0 : (a < 0 ? -1.0 : 0.0);
    case Function::atan2:
        return std::atan2(a, b) * degrees_per_radian;
    case Function::min:
        return b < a ? b : a;
    case Function::max:
        return b > a ? b : a;
    case Function::ran:
        return a * random->uniform01();
    case Function::nran:
        return a + b * random->normal();
    case Function::uniform:
        return a + (b - a) * random->uniform01();
    case Function::view_function:
        [[unlikely]] return evaluating_view_function(a, b);
    case Function::view_curve_x:
    case Function::view_curve_y:
    case Function::view_curve_z:
        [[unlikely]] return evaluating_view_curve(
            static_cast<int>(f) - static_cast<int>(Function::view_curve_x), a, b);
    }
    return 0.0;
}

// One instruction of a statement block (Op::store and after): the new top of the stack and the
// next instruction (a loop jumps back).
struct StatementStep {
    double* top;
    std::uint32_t pc;
};
inline StatementStep run_statement_instruction(Instruction in, std::uint32_t pc, double* top,
                                               double* slots, BlockState& state) {
    switch (in.op) {
    case Op::store:
        slots[in.arg] = *top--;
        break;
    case Op::load_global:
        *++top = state.globals[in.arg];
        break;
    case Op::store_global:
        state.globals[in.arg] = *top--;
        break;
    case Op::pop:
        --top;
        break;
    case Op::loop: {
        const std::uint32_t cost = pc - in.arg;
        if (state.budget < cost) state.out_of_budget();
        state.budget -= cost;
        pc = in.arg;
        break;
    }
    case Op::check_index: {
        const double index = std::trunc(*top);
        // The negated test also catches NaN.
        if (!(index >= 0.0 && index < state.grammar->blocks.sites[in.arg].size))
            state.out_of_bounds(in.arg, *top);
        *top = index;
        break;
    }
    case Op::load_element:
        *top = state.globals[in.arg + static_cast<std::uint32_t>(*top)];
        break;
    case Op::store_element:
        top -= 2;
        state.globals[in.arg + static_cast<std::uint32_t>(top[1])] = top[2];
        break;
    case Op::rem:
        --top;
        *top = std::fmod(top[0], top[1]);
        break;
    case Op::print: {
        const std::uint32_t n = state.grammar->blocks.formats[in.arg].arguments;
        top -= n;
        state.print(in.arg, top + 1);
        break;
    }
    case Op::srand:
        state.reseed(*top--);
        break;
    case Op::stop:
        if (*top-- != 0.0) state.stop = true;
        break;
    default:
        break; // the expression instructions are run_code's
    }
    return {top, pc};
}

// Runs expression or block code. Only `Statements` code (blocks, and expressions that read
// globals or arrays) may hold the statement instructions and needs `state`; the other
// instantiation is the expression interpreter as it was before blocks existed.
template <bool Statements>
inline double run_code(const Instruction* code, std::uint32_t count, const double* constants,
                       double* slots, Random& random, double* stack, BlockState* state = nullptr) {
    double* top = stack - 1; // points at the top element
    for (std::uint32_t pc = 0; pc < count;) {
        const Instruction in = code[pc++];
        switch (in.op) {
        case Op::constant:
            *++top = constants[in.arg];
            break;
        case Op::load:
            *++top = slots[in.arg];
            break;
        case Op::neg:
            *top = -*top;
            break;
        case Op::logical_not:
            *top = *top == 0.0 ? 1.0 : 0.0;
            break;
        case Op::add:
            --top;
            *top = top[0] + top[1];
            break;
        case Op::sub:
            --top;
            *top = top[0] - top[1];
            break;
        case Op::mul:
            --top;
            *top = top[0] * top[1];
            break;
        case Op::div:
            --top;
            *top = top[0] / top[1];
            break;
        case Op::pow:
            --top;
            *top = std::pow(top[0], top[1]);
            break;
        case Op::lt:
            --top;
            *top = top[0] < top[1] ? 1.0 : 0.0;
            break;
        case Op::le:
            --top;
            *top = top[0] <= top[1] ? 1.0 : 0.0;
            break;
        case Op::gt:
            --top;
            *top = top[0] > top[1] ? 1.0 : 0.0;
            break;
        case Op::ge:
            --top;
            *top = top[0] >= top[1] ? 1.0 : 0.0;
            break;
        case Op::eq:
            --top;
            *top = top[0] == top[1] ? 1.0 : 0.0;
            break;
        case Op::ne:
            --top;
            *top = top[0] != top[1] ? 1.0 : 0.0;
            break;
        case Op::to_bool:
            *top = *top != 0.0 ? 1.0 : 0.0;
            break;
        case Op::jump:
            pc = in.arg;
            break;
        case Op::jump_if_false:
            if (*top-- == 0.0) pc = in.arg;
            break;
        case Op::and_jump:
            if (*top == 0.0) {
                *top = 0.0;
                pc = in.arg;
            } else {
                --top;
            }
            break;
        case Op::or_jump:
            if (*top != 0.0) {
                *top = 1.0;
                pc = in.arg;
            } else {
                --top;
            }
            break;
        case Op::call1:
            *top = apply_function(Function(in.arg), *top, 0.0, &random);
            break;
        case Op::call2:
            --top;
            *top = apply_function(Function(in.arg), top[0], top[1], &random);
            break;
        default:
            if constexpr (Statements) {
                const StatementStep next = run_statement_instruction(in, pc, top, slots, *state);
                top = next.top;
                pc = next.pc;
            }
            break;
        }
    }
    return *top;
}

// Kind::statements code, out of line (rewriter.cpp) so that `evaluate` stays as small as it was
// before blocks existed, and is inlined where productions without blocks are rewritten.
double evaluate_statements(const GrammarData& g, const Expression& e, double* slots, Random& random,
                           double* stack, BlockState* state);

// `Blocks` false: for a grammar without statements, where no expression is Kind::statements.
template <bool Blocks = true>
inline double evaluate(const GrammarData& g, const Expression& e, double* slots, Random& random,
                       double* stack, BlockState* state = nullptr) {
    switch (e.kind) {
    case Expression::Kind::constant:
        return e.value;
    case Expression::Kind::slot:
        return slots[e.slot];
    case Expression::Kind::code:
        break;
    case Expression::Kind::statements:
        if constexpr (Blocks) return evaluate_statements(g, e, slots, random, stack, state);
        break;
    }
    return run_code<false>(g.code.data() + e.first, e.count, g.constants.data(), slots, random,
                           stack, nullptr);
}

} // namespace ramus::detail
