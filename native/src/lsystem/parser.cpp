// Lexer and parser of the grammar language (GRAMMAR.md, docs/grammar.md): one pass over the
// lines, every error collected with its line and column, recovery at the next line.
#include "lsystem/expression.hpp"
#include "lsystem/grammar_data.hpp"
#include "lsystem/source.hpp"
#include "lsystem/view_settings.hpp"
#include "ramus/lsystem.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <utility>

namespace ramus {
namespace detail {
namespace {

// Thrown inside one statement; the parser records it and goes on with the next line.
struct Failure {
    std::size_t column; // 0-based byte offset in the line
    std::string message;
};

struct Node {
    // global: a global variable (`slot` is its index); checked: `a` as an array index, checked
    // against sites[slot]; element: the array element at global `slot` + the index `a`.
    enum class Kind : std::uint8_t {
        number,
        slot,
        unary,
        binary,
        ternary,
        logical,
        call,
        global,
        checked,
        element
    };
    Kind kind = Kind::number;
    Op op = Op::add;
    Function function = Function::sin;
    double value = 0.0;
    std::uint32_t slot = 0;
    int a = -1, b = -1, c = -1;
    bool random = false;
};

std::string lower(std::string_view s) {
    std::string out(s);
    for (auto& c : out)
        if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    return out;
}

struct FunctionInfo {
    const char* name;
    Function function;
    int arity;
    bool random;
};

constexpr FunctionInfo function_table[] = {
    {"sin", Function::sin, 1, false},     {"cos", Function::cos, 1, false},
    {"tan", Function::tan, 1, false},     {"asin", Function::asin, 1, false},
    {"acos", Function::acos, 1, false},   {"atan", Function::atan, 1, false},
    {"atan2", Function::atan2, 2, false}, {"sqrt", Function::sqrt, 1, false},
    {"exp", Function::exp, 1, false},     {"log", Function::log, 1, false},
    {"floor", Function::floor, 1, false}, {"ceil", Function::ceil, 1, false},
    {"trunc", Function::trunc, 1, false}, {"abs", Function::abs, 1, false},
    {"fabs", Function::abs, 1, false}, // cpfg's name
    {"sign", Function::sign, 1, false},   {"min", Function::min, 2, false},
    {"max", Function::max, 2, false},     {"ran", Function::ran, 1, true},
    {"nran", Function::nran, 2, true},    {"uniform", Function::uniform, 2, true},
};

double fold_binary(Op op, double a, double b) {
    switch (op) {
    case Op::add:
        return a + b;
    case Op::sub:
        return a - b;
    case Op::mul:
        return a * b;
    case Op::div:
        return a / b;
    case Op::pow:
        return std::pow(a, b);
    case Op::lt:
        return a < b;
    case Op::le:
        return a <= b;
    case Op::gt:
        return a > b;
    case Op::ge:
        return a >= b;
    case Op::eq:
        return a == b;
    case Op::ne:
        return a != b;
    case Op::rem:
        return std::fmod(a, b);
    default:
        return 0.0;
    }
}

// C library calls that cpfg's grammars may make and Ramus refuses: a grammar pasted from anywhere
// must not reach the file system or the process.
constexpr const char* refused_calls[] = {
    "fopen", "fclose", "fprintf", "fscanf", "fflush",  "fread",    "fwrite", "fgets", "fputs",
    "fputc", "fgetc",  "puts",    "scanf",  "sprintf", "snprintf", "system", "popen", "exit",
    "abort", "remove", "rename",  "getenv", "unlink",  "exec",     "execl",  "execv", "fork"};

bool is_refused_call(std::string_view name) {
    for (const char* r : refused_calls)
        if (name == r) return true;
    return false;
}

std::string refusal(std::string_view name) {
    std::string message(1, '\'');
    message.append(name);
    message.append("' is refused: a grammar may not open files or touch the process (grammars "
                   "are pasted from anywhere); printf prints to the console");
    return message;
}

// Where statements are being parsed: not at all, in an L-system block (`Start:`...: new
// variables are global) or in a production's block (new variables are its locals).
enum class Scope { none, lsystem, production };

enum class Section { main, homomorphism, decomposition, done };

class Parser {
public:
    Parser(std::string_view text, std::string_view filename, std::vector<Diagnostic>* warnings,
           const Limits& limits, const SourceOptions& options)
        : warnings_(warnings), limits_(limits),
          source_(read_source(text, filename, options, limits, warnings)) {
        g_.filename = std::string(filename);
        g_.view = options.view;
        errors_ = std::move(source_.errors);
    }

    GrammarData run() {
        // After a preprocessor error the text is not what the artist meant: its errors alone.
        if (!errors_.empty() && source_.files[0].has_directives)
            throw GrammarError(std::move(errors_));
        for (std::size_t i = 0; i < source_.lines.size(); ++i) {
            line_index_ = i;
            join_block_lines(i);
            text_ = &source_.lines[i].text;
            try {
                statement();
            } catch (const Failure& f) {
                error(i, f.column, f.message);
            }
        }
        if (g_.view)
            for (const auto& [line, message] :
                 apply_view_settings(*g_.view, g_.turtle, inline_view_commands_))
                if (warnings_)
                    warnings_->push_back(
                        make(line, 0, std::move(message), Diagnostic::Severity::warning));
        finish();
        if (!errors_.empty()) throw GrammarError(std::move(errors_));
        return std::move(g_);
    }

private:
    // ---- lines -------------------------------------------------------------------------------
    // Braces minus closing braces in text[begin, end), strings skipped.
    static int brace_balance(const std::string& t, std::size_t begin = 0) {
        int depth = 0;
        for (std::size_t i = begin; i < t.size(); ++i) {
            if (t[i] == '"') {
                for (++i; i < t.size() && t[i] != '"'; ++i)
                    if (t[i] == '\\') ++i;
            } else if (t[i] == '{') {
                ++depth;
            } else if (t[i] == '}') {
                --depth;
            }
        }
        return depth;
    }

    // Where the statement blocks of a line start: after the colon of `Start:`, `Define:`... or
    // of a production head whose arrow is on a later line; npos for any other line (a successor
    // may open a polygon `{` that another production closes).
    static std::size_t block_region(const std::string& t) {
        int depth = 0;
        std::size_t colon = std::string::npos;
        for (std::size_t i = 0; i < t.size(); ++i) {
            const char c = t[i];
            if (c == '(') ++depth;
            if (c == ')') --depth;
            if (c == '-' && i + 1 < t.size() && t[i + 1] == '>' && depth == 0)
                return std::string::npos; // the arrow is here: nothing spans lines
            if (c == ':' && depth == 0 && colon == std::string::npos) colon = i;
        }
        if (colon == std::string::npos) return std::string::npos;
        std::string key;
        for (std::size_t i = 0; i < colon; ++i)
            if (!is_space(t[i]))
                key += static_cast<char>(t[i] >= 'A' && t[i] <= 'Z' ? t[i] - 'A' + 'a' : t[i]);
        if (key == "axiom" || key == "ignore" || key == "consider") return std::string::npos;
        return colon + 1;
    }

    // cpfg reads the newlines inside a statement block's braces as white space: a line that
    // leaves a block open takes the following lines in.
    void join_block_lines(std::size_t i) {
        auto& lines = source_.lines;
        const std::size_t region = block_region(lines[i].text);
        if (region == std::string::npos) return;
        int depth = brace_balance(lines[i].text, region);
        if (depth <= 0) return;
        if (balances_.empty()) { // once per file, so that many unclosed blocks scan integers
            balances_.reserve(lines.size());
            for (const auto& line : lines)
                balances_.push_back(brace_balance(line.text));
        }
        std::size_t last = i;
        while (depth > 0 && last + 1 < lines.size())
            depth += balances_[++last];
        // A block never closed takes nothing in: its error stays on its line, the rest of the
        // file is read as it stands.
        if (depth > 0) return;
        for (std::size_t next = i + 1; next <= last; ++next)
            append_line(lines[i], lines[next], source_.pieces, ' ');
    }

    // ---- diagnostics -------------------------------------------------------------------------
    Diagnostic make(std::size_t line, std::size_t column, std::string message,
                    Diagnostic::Severity severity) const {
        return source_.diagnose(line, column, std::move(message), severity);
    }
    void error(std::size_t line, std::size_t column, std::string message) {
        errors_.push_back(make(line, column, std::move(message), Diagnostic::Severity::error));
    }
    void warning(std::size_t column, std::string message) {
        if (warnings_)
            warnings_->push_back(
                make(line_index_, column, std::move(message), Diagnostic::Severity::warning));
    }
    [[noreturn]] static void fail(std::size_t column, std::string message) {
        throw Failure{column, std::move(message)};
    }

    // ---- character cursor over the current line ---------------------------------------------
    const std::string& text() const { return *text_; }
    char at(std::size_t i) const { return i < end_ ? text()[i] : '\0'; }
    void skip_spaces() {
        while (pos_ < end_ && is_space(text()[pos_]))
            ++pos_;
    }
    bool at_end() {
        skip_spaces();
        return pos_ >= end_;
    }
    void set_range(std::size_t begin, std::size_t end) {
        pos_ = begin;
        end_ = end;
    }
    std::string describe(std::size_t i) const {
        // Inside a block the range ends at its '}', which is worth naming.
        if (i >= end_ && (scope_ == Scope::none || i >= text().size())) return "end of line";
        return std::string("'") + text()[i] + "'";
    }

    // ---- expressions -------------------------------------------------------------------------
    struct DepthGuard {
        Parser& p;
        DepthGuard(Parser& parser, std::size_t column) : p(parser) {
            // A limit, not a grammar error (exit status 3), but it still names the place.
            if (++p.depth_ > p.limits_.max_expression_depth) {
                const Diagnostic where =
                    p.make(p.line_index_, column, "", Diagnostic::Severity::error);
                throw LimitError("expression nesting depth", p.limits_.max_expression_depth,
                                 "at " + where.file + ":" + std::to_string(where.line) + ":" +
                                     std::to_string(where.column) +
                                     "; raise the limit with --max-expression-depth (Python: "
                                     "max_expression_depth=)",
                                 "max_expression_depth");
            }
        }
        ~DepthGuard() { --p.depth_; }
    };

    int add_node(Node n) {
        nodes_.push_back(n);
        return static_cast<int>(nodes_.size() - 1);
    }
    int number_node(double v) {
        Node n;
        n.kind = Node::Kind::number;
        n.value = v;
        return add_node(n);
    }
    bool is_number(int n) const {
        return nodes_[static_cast<std::size_t>(n)].kind == Node::Kind::number;
    }
    double number_of(int n) const { return nodes_[static_cast<std::size_t>(n)].value; }
    bool random_of(int n) const { return nodes_[static_cast<std::size_t>(n)].random; }

    int binary(Op op, int a, int b) {
        if (is_number(a) && is_number(b))
            return number_node(fold_binary(op, number_of(a), number_of(b)));
        Node n;
        n.kind = Node::Kind::binary;
        n.op = op;
        n.a = a;
        n.b = b;
        n.random = random_of(a) || random_of(b);
        return add_node(n);
    }

    // Reads a two- or one-character operator at the cursor without consuming it.
    std::string_view peek_operator() {
        skip_spaces();
        if (pos_ >= end_) return {};
        const std::string_view rest(text().data() + pos_, end_ - pos_);
        for (std::string_view op : {"&&", "||", "==", "!=", "<=", ">="})
            if (rest.substr(0, 2) == op) return rest.substr(0, 2);
        return rest.substr(0, 1);
    }

    int parse_expression() {
        skip_spaces();
        DepthGuard guard(*this, pos_);
        const int condition = parse_or();
        if (peek_operator() == "?") {
            const std::size_t column = pos_;
            ++pos_;
            const int yes = parse_expression();
            if (peek_operator() != ":") fail(pos_, "expected ':' of '?:' before " + describe(pos_));
            ++pos_;
            const int no = parse_expression();
            (void)column;
            if (is_number(condition)) return number_of(condition) != 0.0 ? yes : no;
            Node n;
            n.kind = Node::Kind::ternary;
            n.a = condition;
            n.b = yes;
            n.c = no;
            n.random = random_of(condition) || random_of(yes) || random_of(no);
            return add_node(n);
        }
        return condition;
    }

    int logical(Op op, int a, int b) {
        if (is_number(a) && is_number(b)) {
            const bool x = number_of(a) != 0.0, y = number_of(b) != 0.0;
            return number_node(op == Op::and_jump ? (x && y) : (x || y));
        }
        Node n;
        n.kind = Node::Kind::logical;
        n.op = op;
        n.a = a;
        n.b = b;
        n.random = random_of(a) || random_of(b);
        return add_node(n);
    }

    int parse_or() {
        int left = parse_and();
        while (peek_operator() == "||") {
            pos_ += 2;
            left = logical(Op::or_jump, left, parse_and());
        }
        return left;
    }
    int parse_and() {
        int left = parse_equality();
        while (peek_operator() == "&&") {
            pos_ += 2;
            left = logical(Op::and_jump, left, parse_equality());
        }
        return left;
    }
    int parse_equality() {
        int left = parse_relational();
        for (;;) {
            const auto op = peek_operator();
            if (op == "==" || op == "!=") {
                pos_ += 2;
                left = binary(op == "==" ? Op::eq : Op::ne, left, parse_relational());
            } else if (op == "=") {
                fail(pos_, "'=' is not an operator (compare with '==')");
            } else {
                return left;
            }
        }
    }
    int parse_relational() {
        int left = parse_additive();
        for (;;) {
            const auto op = peek_operator();
            Op code;
            if (op == "<")
                code = Op::lt;
            else if (op == "<=")
                code = Op::le;
            else if (op == ">")
                code = Op::gt;
            else if (op == ">=")
                code = Op::ge;
            else
                return left;
            pos_ += op.size();
            left = binary(code, left, parse_additive());
        }
    }
    int parse_additive() {
        int left = parse_multiplicative();
        for (;;) {
            const auto op = peek_operator();
            if (op != "+" && op != "-") return left;
            ++pos_;
            left = binary(op == "+" ? Op::add : Op::sub, left, parse_multiplicative());
        }
    }
    int parse_multiplicative() {
        int left = parse_unary();
        for (;;) {
            const auto op = peek_operator();
            if (op == "%" && scope_ == Scope::none)
                fail(pos_, "'%' is not an operator in expressions (it is the cut module); use "
                           "x - y * floor(x / y) for a remainder (inside statement blocks '%' "
                           "is C's remainder)");
            if (op != "*" && op != "/" && op != "%") return left;
            ++pos_;
            left = binary(op == "*" ? Op::mul : op == "/" ? Op::div : Op::rem, left, parse_unary());
        }
    }
    int parse_unary() {
        skip_spaces();
        const char c = at(pos_);
        if (c == '-' || c == '+' || (c == '!' && at(pos_ + 1) != '=')) {
            DepthGuard guard(*this, pos_);
            ++pos_;
            const int operand = parse_unary();
            if (c == '+') return operand;
            if (is_number(operand))
                return number_node(c == '-' ? -number_of(operand) : (number_of(operand) == 0.0));
            Node n;
            n.kind = Node::Kind::unary;
            n.op = c == '-' ? Op::neg : Op::logical_not;
            n.a = operand;
            n.random = random_of(operand);
            return add_node(n);
        }
        return parse_power();
    }
    int parse_power() {
        const int base = parse_primary();
        if (peek_operator() == "^") {
            DepthGuard guard(*this, pos_);
            ++pos_;
            const int exponent = parse_unary(); // right-associative: 2^3^2 = 2^9
            return binary(Op::pow, base, exponent);
        }
        return base;
    }
    int parse_primary() {
        skip_spaces();
        const std::size_t start = pos_;
        const char c = at(pos_);
        if (c == '(') {
            ++pos_;
            const int inner = parse_expression();
            if (peek_operator() != ")") fail(pos_, "expected ')' before " + describe(pos_));
            ++pos_;
            return inner;
        }
        if (is_digit(c) || (c == '.' && is_digit(at(pos_ + 1)))) return parse_number();
        if (is_ident_start(c)) {
            while (pos_ < end_ && is_ident_char(text()[pos_]))
                ++pos_;
            const std::string name = text().substr(start, pos_ - start);
            skip_spaces();
            if (at(pos_) == '(') return parse_call(name, start);
            if (const ArrayInfo* array = find_array(name)) return parse_element(*array);
            for (const auto& [slot_name, slot] : slot_names_)
                if (slot_name == name) {
                    Node n;
                    n.kind = Node::Kind::slot;
                    n.slot = slot;
                    return add_node(n);
                }
            if (const auto global = find_global(name)) {
                used_global_ = true;
                Node n;
                n.kind = Node::Kind::global;
                n.slot = *global;
                return add_node(n);
            }
            for (const auto& f : function_table)
                if (name == f.name)
                    fail(start, "function '" + name + "' needs its arguments in parentheses");
            const bool variables = scope_ != Scope::none || !globals_.empty();
            fail(start, "unknown identifier '" + name + "'" +
                            (allow_slots_ ? (variables ? " (not a parameter of the predecessor, "
                                                         "a variable or a #define)"
                                                       : " (not a parameter of the predecessor "
                                                         "or a #define)")
                                          : (variables ? " (not a #define or a global variable)"
                                                       : " (not a #define)")));
        }
        if (pos_ >= end_) fail(pos_, "expected an expression before end of line");
        if (c == '%') fail(pos_, "'%' is not an operator in expressions (it is the cut module)");
        if (c == '/' && pos_ > 0 && text()[pos_ - 1] == '/')
            fail(pos_, "expected an expression, found '/' ('//' starts a comment only with "
                       "whitespace before and after it)");
        fail(pos_, "expected an expression, found " + describe(pos_));
    }
    int parse_number() {
        const std::size_t start = pos_;
        while (is_digit(at(pos_)))
            ++pos_;
        if (at(pos_) == '.') {
            ++pos_;
            while (is_digit(at(pos_)))
                ++pos_;
        }
        if (at(pos_) == 'e' || at(pos_) == 'E') {
            std::size_t p = pos_ + 1;
            if (at(p) == '+' || at(p) == '-') ++p;
            if (is_digit(at(p))) {
                pos_ = p;
                while (is_digit(at(pos_)))
                    ++pos_;
            }
        }
        double value = 0.0;
        const char* first = text().data() + start;
        const auto result = std::from_chars(first, text().data() + pos_, value);
        if (result.ec != std::errc() || result.ptr != text().data() + pos_)
            fail(start, "number out of range");
        if (is_ident_start(at(pos_)))
            fail(pos_, "unexpected '" + std::string(1, at(pos_)) + "' after a number");
        return number_node(value);
    }
    int parse_call(const std::string& name, std::size_t start) {
        const FunctionInfo* info = nullptr;
        for (const auto& f : function_table)
            if (name == f.name) info = &f;
        if (!info && is_refused_call(name)) fail(start, refusal(name));
        if (!info && (name == "printf" || name == "srand" || name == "stop"))
            fail(start, "'" + name + "' is a statement: use it inside a block { ... }");
        // The view file's functions and curves, checked against the view below.
        static constexpr FunctionInfo view_functions[] = {
            {"func", Function::view_function, 2, false},
            {"curveX", Function::view_curve_x, 2, false},
            {"curveY", Function::view_curve_y, 2, false},
            {"curveZ", Function::view_curve_z, 2, false},
        };
        for (const auto& f : view_functions)
            if (name == f.name) info = &f;
        if (!info) fail(start, "unknown function '" + name + "'");
        ++pos_; // '('
        std::vector<int> args;
        if (peek_operator() != ")") {
            for (;;) {
                args.push_back(parse_expression());
                const auto op = peek_operator();
                if (op == ",") {
                    ++pos_;
                    continue;
                }
                if (op == ")") break;
                fail(pos_, "expected ',' or ')' in the arguments of '" + name + "', found " +
                               describe(pos_));
            }
        }
        ++pos_; // ')'
        if (static_cast<int>(args.size()) != info->arity)
            fail(start, "function '" + name + "' takes " + std::to_string(info->arity) +
                            (info->arity == 1 ? " argument" : " arguments") + ", got " +
                            std::to_string(args.size()));
        if (info->random && !allow_random_)
            fail(start, "random function '" + name +
                            "' is not allowed here (the value must be "
                            "a constant)");
        const int a = args[0];
        const int b = info->arity > 1 ? args[1] : -1;
        if (info->function == Function::view_function) {
            check_view_function(a, start);
            if (is_number(a) && is_number(b))
                return number_node(view_function_value(g_.view.get(), number_of(a), number_of(b)));
        } else if (const int axis = curve_axis(info->function); axis >= 0) {
            check_view_curve(name, a, start);
            if (is_number(a) && is_number(b))
                return number_node(
                    view_curve_value(g_.view.get(), axis, number_of(a), number_of(b)));
        } else if (!info->random && is_number(a) && (b < 0 || is_number(b)))
            return number_node(
                apply_function(info->function, number_of(a), b < 0 ? 0.0 : number_of(b), nullptr));
        Node n;
        n.kind = Node::Kind::call;
        n.function = info->function;
        n.a = a;
        n.b = b;
        n.random = info->random || random_of(a) || (b >= 0 && random_of(b));
        return add_node(n);
    }

    // func(n, x) needs a view file with function n (when n is a constant, it is checked here).
    void check_view_function(int id, std::size_t column) const {
        const View* view = g_.view.get();
        const std::size_t count = view ? view->functions.size() : 0;
        if (count == 0)
            fail(column, view ? "func(): the view file " + view->file +
                                    " names no function ('function:' or 'function set:')"
                              : std::string("func() needs the functions of a view file (FILE.v "
                                            "beside the grammar, or --view FILE.v)"));
        if (!is_number(id)) return;
        const double n = number_of(id);
        if (!(n >= 1.0) || n != std::floor(n) || n > static_cast<double>(count))
            fail(column, "func(" + format_number(n) + ", ...): the view file " + view->file +
                             " has functions 1 to " + std::to_string(count));
    }

    // curveX/Y/Z's coordinate (0 to 2), or -1 for another function.
    static int curve_axis(Function f) {
        switch (f) {
        case Function::view_curve_x:
            return 0;
        case Function::view_curve_y:
            return 1;
        case Function::view_curve_z:
            return 2;
        default:
            return -1;
        }
    }

    // curveX/Y/Z(n, t) need a view file with curve n (when n is a constant, it is checked here).
    void check_view_curve(const std::string& name, int id, std::size_t column) const {
        const View* view = g_.view.get();
        const std::size_t count = view ? view->curves.size() : 0;
        if (count == 0)
            fail(column,
                 view ? name + "(): the view file " + view->file + " names no curve ('curve:')"
                      : name + "() needs the curves of a view file (FILE.v beside the "
                               "grammar, or --view FILE.v, with 'curve: FILE')");
        if (!is_number(id)) return;
        const double n = number_of(id);
        if (!(n >= 1.0) || n != std::floor(n) || n > static_cast<double>(count))
            fail(column, name + "(" + format_number(n) + ", ...): the view file " + view->file +
                             " has curves 1 to " + std::to_string(count));
    }

    // Emits bytecode for node `index` (jump targets relative to the expression's start),
    // tracking the stack depth. Left-associative chains (a+b+c+...) are walked iteratively, so
    // the recursion is bounded by the parser's nesting limit, not by the length of a sum.
    void emit(int index, std::vector<Instruction>& code, std::uint32_t& depth,
              std::uint32_t& deepest) {
        auto push = [&] { deepest = std::max(deepest, ++depth); };
        auto here = [&] { return static_cast<std::uint32_t>(code.size()); };
        auto node = [&](int i) { return nodes_[static_cast<std::size_t>(i)]; };
        std::vector<int> spine;
        int leaf = index;
        while (node(leaf).kind == Node::Kind::binary || node(leaf).kind == Node::Kind::logical) {
            spine.push_back(leaf);
            leaf = node(leaf).a;
        }
        const Node n = node(leaf);
        switch (n.kind) {
        case Node::Kind::number:
            code.push_back({Op::constant, static_cast<std::uint32_t>(g_.constants.size())});
            g_.constants.push_back(n.value);
            push();
            break;
        case Node::Kind::slot:
            code.push_back({Op::load, n.slot});
            push();
            break;
        case Node::Kind::unary:
            emit(n.a, code, depth, deepest);
            code.push_back({n.op, 0});
            break;
        case Node::Kind::ternary: {
            emit(n.a, code, depth, deepest);
            const auto to_else = here();
            code.push_back({Op::jump_if_false, 0});
            --depth;
            emit(n.b, code, depth, deepest);
            const auto to_end = here();
            code.push_back({Op::jump, 0});
            --depth;
            code[to_else].arg = here();
            emit(n.c, code, depth, deepest);
            code[to_end].arg = here();
            break;
        }
        case Node::Kind::call:
            emit(n.a, code, depth, deepest);
            if (n.b >= 0) {
                emit(n.b, code, depth, deepest);
                --depth;
                code.push_back({Op::call2, static_cast<std::uint32_t>(n.function)});
            } else {
                code.push_back({Op::call1, static_cast<std::uint32_t>(n.function)});
            }
            break;
        case Node::Kind::global:
            code.push_back({Op::load_global, n.slot});
            push();
            break;
        case Node::Kind::checked:
            emit(n.a, code, depth, deepest);
            code.push_back({Op::check_index, n.slot});
            break;
        case Node::Kind::element:
            emit(n.a, code, depth, deepest);
            code.push_back({Op::load_element, n.slot});
            break;
        case Node::Kind::binary:
        case Node::Kind::logical:
            break; // not a leaf
        }
        for (std::size_t k = spine.size(); k-- > 0;) {
            const Node parent = node(spine[k]);
            if (parent.kind == Node::Kind::binary) {
                emit(parent.b, code, depth, deepest);
                code.push_back({parent.op, 0});
                --depth;
            } else {
                const auto jump = here();
                code.push_back({parent.op, 0});
                --depth;
                emit(parent.b, code, depth, deepest);
                code.push_back({Op::to_bool, 0});
                code[jump].arg = here();
            }
        }
    }

    std::uint32_t compile(int root) {
        const Node& n = nodes_[static_cast<std::size_t>(root)];
        Expression e;
        e.random = n.random;
        if (n.kind == Node::Kind::number) {
            e.kind = Expression::Kind::constant;
            e.value = n.value;
        } else if (n.kind == Node::Kind::slot) {
            e.kind = Expression::Kind::slot;
            e.slot = n.slot;
        } else {
            std::vector<Instruction> code;
            std::uint32_t depth = 0, deepest = 0;
            emit(root, code, depth, deepest);
            const bool statements = std::any_of(code.begin(), code.end(),
                                                [](Instruction in) { return in.op >= Op::store; });
            e.kind = statements ? Expression::Kind::statements : Expression::Kind::code;
            e.first = static_cast<std::uint32_t>(g_.code.size());
            e.count = static_cast<std::uint32_t>(code.size());
            e.stack = deepest;
            g_.max_stack = std::max(g_.max_stack, deepest);
            g_.code.insert(g_.code.end(), code.begin(), code.end());
        }
        g_.expressions.push_back(e);
        nodes_.clear();
        return static_cast<std::uint32_t>(g_.expressions.size() - 1);
    }

    // A whole segment [pos_, end_) as one expression.
    int parse_segment_expression(const char* what) {
        const int root = parse_expression();
        if (!at_end()) fail(pos_, std::string("unexpected ") + describe(pos_) + " in " + what);
        return root;
    }

    // A constant expression filling the rest of the statement.
    double constant_value(const char* what) {
        allow_random_ = false;
        allow_slots_ = false;
        slot_names_.clear();
        const std::size_t start = (skip_spaces(), pos_);
        if (pos_ >= end_) fail(pos_, std::string("expected a value for ") + what);
        const int root = parse_segment_expression(what);
        allow_random_ = true;
        if (!is_number(root)) fail(start, std::string(what) + " must be a constant");
        const double v = number_of(root);
        nodes_.clear();
        return v;
    }
    std::uint64_t integer_value(const char* what, std::uint64_t max) {
        const std::size_t start = (skip_spaces(), pos_);
        const double v = constant_value(what);
        if (!(v >= 0.0) || v != std::floor(v) || v > static_cast<double>(max))
            fail(start, std::string(what) + " must be a whole number from 0 to " +
                            std::to_string(max) + ", got " + format_number(v));
        return static_cast<std::uint64_t>(v);
    }

    // ---- statement blocks (docs/grammar.md "Statements") -------------------------------------
    static constexpr std::uint64_t max_array_elements = 1u << 24;

    struct ArrayInfo {
        std::string name;
        std::uint32_t base = 0;          // first element in the globals
        std::vector<std::uint32_t> dims; // extents
    };

    const ArrayInfo* find_array(std::string_view name) const {
        for (const auto& a : arrays_)
            if (a.name == name) return &a;
        return nullptr;
    }
    std::optional<std::uint32_t> find_global(std::string_view name) const {
        for (const auto& [global, index] : globals_)
            if (global == name) return index;
        return std::nullopt;
    }
    const std::uint32_t* find_slot(std::string_view name) const {
        for (const auto& [slot_name, slot] : slot_names_)
            if (slot_name == name) return &slot;
        return nullptr;
    }

    // A run-time check at `column` of the current line.
    std::uint32_t add_site(std::size_t column, const std::string& array, std::uint32_t size) {
        RuntimeSite site;
        site.where = make(line_index_, column, "", Diagnostic::Severity::error);
        site.array = array;
        site.size = size;
        g_.blocks.sites.push_back(std::move(site));
        return static_cast<std::uint32_t>(g_.blocks.sites.size() - 1);
    }

    // `name[i][j]...` at the cursor (after the name): the flat index, checked per dimension.
    int parse_index(const ArrayInfo& array) {
        int flat = -1;
        std::uint32_t stride = 1;
        for (auto d : array.dims)
            stride *= d;
        for (std::size_t k = 0; k < array.dims.size(); ++k) {
            skip_spaces();
            if (at(pos_) != '[')
                fail(pos_, "array '" + array.name + "' has " + std::to_string(array.dims.size()) +
                               (array.dims.size() == 1 ? " dimension" : " dimensions") +
                               ": expected '[' before " + describe(pos_));
            const std::size_t open = pos_++;
            const int index = parse_expression();
            if (peek_operator() != "]") fail(pos_, "expected ']' before " + describe(pos_));
            ++pos_;
            const std::uint32_t extent = array.dims[k];
            stride /= extent;
            if (is_number(index)) {
                const double v = std::trunc(number_of(index));
                if (!(v >= 0.0 && v < extent))
                    fail(open, "index " + format_number(number_of(index)) + " is outside array '" +
                                   array.name + "' (valid: 0 to " + std::to_string(extent - 1) +
                                   ")");
            }
            Node checked;
            checked.kind = Node::Kind::checked;
            checked.a = index;
            checked.slot = add_site(open, array.name, extent);
            checked.random = random_of(index);
            int term = add_node(checked);
            if (stride != 1) term = binary(Op::mul, term, number_node(stride));
            flat = flat < 0 ? term : binary(Op::add, flat, term);
        }
        skip_spaces();
        if (at(pos_) == '[')
            fail(pos_, "array '" + array.name + "' has only " + std::to_string(array.dims.size()) +
                           (array.dims.size() == 1 ? " dimension" : " dimensions"));
        return flat;
    }
    int parse_element(const ArrayInfo& array) {
        const int flat = parse_index(array);
        Node n;
        n.kind = Node::Kind::element;
        n.a = flat;
        n.slot = array.base;
        n.random = random_of(flat);
        used_global_ = true;
        return add_node(n);
    }

    // The `}` that closes the `{` at `open`, before `end`; braces in strings do not count.
    std::size_t matching_brace(std::size_t open, std::size_t end) const {
        int depth = 0;
        const std::string& t = text();
        for (std::size_t i = open; i < end; ++i) {
            const char c = t[i];
            if (c == '"') {
                for (++i; i < end && t[i] != '"'; ++i)
                    if (t[i] == '\\') ++i;
            } else if (c == '{') {
                ++depth;
            } else if (c == '}' && --depth == 0) {
                return i;
            }
        }
        return std::string::npos;
    }

    // Reads an identifier at the cursor (after spaces) without consuming it.
    std::string_view peek_word() {
        skip_spaces();
        std::size_t e = pos_;
        while (e < end_ && is_ident_char(text()[e]))
            ++e;
        if (e == pos_ || !is_ident_start(text()[pos_])) return {};
        return std::string_view(text()).substr(pos_, e - pos_);
    }
    void expect(char c, const char* what) {
        skip_spaces();
        if (at(pos_) != c)
            fail(pos_, std::string("expected '") + c + "' " + what + ", found " + describe(pos_));
        ++pos_;
    }

    // Block code in the making: instructions relative to the block's start.
    struct BlockCode {
        std::vector<Instruction> code;
        std::uint32_t deepest = 0;
    };
    std::uint32_t here(const BlockCode& b) const {
        return static_cast<std::uint32_t>(b.code.size());
    }
    // Emits an expression statement's code leaving its value on the stack (depth 1).
    void emit_value(int node, BlockCode& b) {
        std::uint32_t depth = 0;
        emit(node, b.code, depth, b.deepest);
    }

    // Parses `{ statements }` with the `{` at `open` and emits it as one block expression.
    std::int32_t compile_block(std::size_t open, Scope scope) {
        const std::size_t close = matching_brace(open, end_);
        if (close == std::string::npos) fail(open, "'{' of a statement block is never closed");
        const Scope saved_scope = scope_;
        scope_ = scope;
        BlockCode b;
        const std::size_t saved_end = end_;
        set_range(open + 1, close);
        while (!at_end())
            statement_in_block(b);
        set_range(close + 1, saved_end);
        scope_ = saved_scope;
        // The interpreter returns its top value: a block leaves a 0.
        b.code.push_back({Op::constant, static_cast<std::uint32_t>(g_.constants.size())});
        g_.constants.push_back(0.0);
        b.deepest = std::max<std::uint32_t>(b.deepest, 1);
        Expression e;
        e.kind = Expression::Kind::statements;
        e.first = static_cast<std::uint32_t>(g_.code.size());
        e.count = static_cast<std::uint32_t>(b.code.size());
        e.stack = b.deepest;
        g_.max_stack = std::max(g_.max_stack, b.deepest);
        g_.code.insert(g_.code.end(), b.code.begin(), b.code.end());
        g_.expressions.push_back(e);
        g_.blocks.any = true;
        const auto id = static_cast<std::uint32_t>(g_.expressions.size() - 1);
        g_.blocks.block_sites.emplace_back(id, add_site(open, "", 0));
        return static_cast<std::int32_t>(id);
    }

    // One statement at the cursor, inside [pos_, end_).
    void statement_in_block(BlockCode& b) {
        DepthGuard guard(*this, pos_);
        skip_spaces();
        const std::size_t start = pos_;
        const char c = at(pos_);
        if (c == ';') {
            ++pos_;
            return;
        }
        if (c == '{') {
            const std::size_t close = matching_brace(pos_, end_);
            if (close == std::string::npos) fail(pos_, "'{' is never closed");
            const std::size_t saved_end = end_;
            set_range(pos_ + 1, close);
            while (!at_end())
                statement_in_block(b);
            set_range(close + 1, saved_end);
            return;
        }
        const std::string word(peek_word());
        if (word == "if") {
            pos_ += 2;
            const int condition = parenthesized("after 'if'");
            emit_value(condition, b);
            const auto to_else = here(b);
            b.code.push_back({Op::jump_if_false, 0});
            statement_in_block(b);
            if (peek_word() == "else") {
                pos_ += 4;
                const auto to_end = here(b);
                b.code.push_back({Op::jump, 0});
                b.code[to_else].arg = here(b);
                statement_in_block(b);
                b.code[to_end].arg = here(b);
            } else {
                b.code[to_else].arg = here(b);
            }
            return;
        }
        if (word == "while") {
            pos_ += 5;
            const auto top = here(b);
            const int condition = parenthesized("after 'while'");
            emit_value(condition, b);
            const auto to_end = here(b);
            b.code.push_back({Op::jump_if_false, 0});
            statement_in_block(b);
            b.code.push_back({Op::loop, top});
            b.code[to_end].arg = here(b);
            return;
        }
        if (word == "do") {
            pos_ += 2;
            const auto top = here(b);
            statement_in_block(b);
            if (peek_word() != "while")
                fail(pos_,
                     "expected 'while (...)' after the body of 'do', found " + describe(pos_));
            pos_ += 5;
            const int condition = parenthesized("after 'while'");
            expect(';', "after 'do ... while (...)'");
            emit_value(condition, b);
            const auto to_end = here(b);
            b.code.push_back({Op::jump_if_false, 0});
            b.code.push_back({Op::loop, top});
            b.code[to_end].arg = here(b);
            return;
        }
        if (word == "for") {
            pos_ += 3;
            expect('(', "after 'for'");
            skip_spaces();
            if (at(pos_) != ';') simple_statement(b);
            expect(';', "after the first part of 'for'");
            const auto top = here(b);
            std::int64_t to_end = -1;
            skip_spaces();
            if (at(pos_) != ';') {
                const int condition = parse_expression();
                emit_value(condition, b);
                to_end = here(b);
                b.code.push_back({Op::jump_if_false, 0});
            }
            expect(';', "after the condition of 'for'");
            // The step is written before the body and runs after it: parsed again there.
            const std::size_t step = pos_;
            const std::size_t close = closing_parenthesis(pos_, end_);
            if (close == std::string::npos) fail(pos_, "expected ')' to close 'for ('");
            set_range(close + 1, end_);
            statement_in_block(b);
            const std::size_t after = pos_, saved_end = end_;
            set_range(step, close);
            if (!at_end()) simple_statement(b);
            if (!at_end()) fail(pos_, "unexpected " + describe(pos_) + " in the step of 'for'");
            set_range(after, saved_end);
            b.code.push_back({Op::loop, top});
            if (to_end >= 0) b.code[static_cast<std::size_t>(to_end)].arg = here(b);
            return;
        }
        if (word == "else") fail(start, "'else' without 'if'");
        if (word == "array")
            fail(start, "'array' declares global arrays: only inside 'Define: { ... }'");
        simple_statement(b);
        expect(';', "after a statement");
    }

    // The `)` at depth 0 in [begin, end) (the cursor is inside one open parenthesis).
    std::size_t closing_parenthesis(std::size_t begin, std::size_t end) const {
        int depth = 0;
        for (std::size_t i = begin; i < end; ++i) {
            const char c = text()[i];
            if (c == '(') {
                ++depth;
            } else if (c == ')') {
                if (depth == 0) return i;
                --depth;
            }
        }
        return std::string::npos;
    }

    int parenthesized(const char* what) {
        expect('(', what);
        const int e = parse_expression();
        expect(')', "to close the condition");
        return e;
    }

    // An assignment, printf, srand, stop or an expression, without its `;`.
    void simple_statement(BlockCode& b) {
        skip_spaces();
        const std::size_t start = pos_;
        const std::string name(peek_word());
        if (name.empty()) {
            const int e = parse_expression();
            emit_value(e, b);
            b.code.push_back({Op::pop, 0});
            return;
        }
        pos_ += name.size();
        skip_spaces();
        if (name == "printf" && at(pos_) == '(') return printf_statement(b, start);
        if ((name == "srand" || name == "stop") &&
            (at(pos_) == '(' || at(pos_) == ';' || pos_ >= end_)) {
            int value = -1;
            if (at(pos_) == '(') {
                ++pos_;
                if (peek_operator() != ")") value = parse_expression();
                expect(')', ("to close '" + name + "('").c_str());
            }
            if (value < 0) {
                if (name == "srand") fail(start, "srand needs a seed: srand(n)");
                value = number_node(1.0); // cpfg's stop without an argument stops
            }
            emit_value(value, b);
            b.code.push_back({name == "srand" ? Op::srand : Op::stop, 0});
            return;
        }
        if (is_refused_call(name)) fail(start, refusal(name));
        // An assignment target: `name =`, `name op=`, `name[i] =`.
        const ArrayInfo* array = find_array(name);
        int index = -1;
        const std::size_t after_name = pos_;
        if (array && at(pos_) == '[') index = parse_index(*array);
        skip_spaces();
        const char c = at(pos_), c2 = at(pos_ + 1);
        const bool compound = (c == '+' || c == '-' || c == '*' || c == '/') && c2 == '=';
        if (!(c == '=' && c2 != '=') && !compound) {
            // An expression statement (a call whose value is dropped).
            pos_ = start;
            const int e = parse_expression();
            emit_value(e, b);
            b.code.push_back({Op::pop, 0});
            return;
        }
        if (array && index < 0)
            fail(after_name,
                 "array '" + name + "' is assigned element by element: " + name + "[i] = ...");
        pos_ += compound ? 2 : 1;
        for (const auto& f : function_table)
            if (name == f.name) fail(start, "'" + name + "' is a function and cannot be assigned");
        int value = parse_expression();
        std::uint32_t depth = 0;
        if (array) {
            // index, then value, then store_element; the index is evaluated once.
            emit(index, b.code, depth, b.deepest);
            if (compound) {
                // globals[base + i] op value: load the element again from the same index.
                Node element;
                element.kind = Node::Kind::element;
                element.a = index;
                element.slot = array->base;
                value = binary(compound_op(c), add_node(element), value);
            }
            emit(value, b.code, depth, b.deepest);
            b.code.push_back({Op::store_element, array->base});
            return;
        }
        const std::uint32_t* slot = find_slot(name);
        std::optional<std::uint32_t> global = slot ? std::nullopt : find_global(name);
        if (!slot && !global) {
            if (compound) fail(start, "'" + name + "' is not a variable yet: assign it first");
            if (scope_ == Scope::production) {
                slot_names_.emplace_back(name, next_slot_++);
                slot = &slot_names_.back().second;
            } else {
                global = static_cast<std::uint32_t>(g_.blocks.initial_globals.size());
                g_.blocks.initial_globals.push_back(0.0);
                globals_.emplace_back(name, *global);
            }
        }
        if (compound) {
            Node current;
            current.kind = slot ? Node::Kind::slot : Node::Kind::global;
            current.slot = slot ? *slot : *global;
            value = binary(compound_op(c), add_node(current), value);
        }
        emit(value, b.code, depth, b.deepest);
        if (slot)
            b.code.push_back({Op::store, *slot});
        else
            b.code.push_back({Op::store_global, *global});
    }
    static Op compound_op(char c) {
        return c == '+' ? Op::add : c == '-' ? Op::sub : c == '*' ? Op::mul : Op::div;
    }

    // `printf("format", values...)`: numeric conversions only, checked here.
    void printf_statement(BlockCode& b, std::size_t start) {
        ++pos_; // '('
        skip_spaces();
        if (at(pos_) != '"') fail(pos_, "printf needs a string in double quotes first");
        const std::size_t quote = pos_++;
        PrintFormat format;
        std::size_t conversions = 0;
        for (;;) {
            if (pos_ >= end_) fail(quote, "the string of printf is never closed");
            char c = text()[pos_++];
            if (c == '"') break;
            if (c == '\\') {
                if (pos_ >= end_) fail(quote, "the string of printf is never closed");
                const char e = text()[pos_++];
                c = e == 'n' ? '\n' : e == 't' ? '\t' : e;
                format.text += c;
                continue;
            }
            if (c == '%') {
                const std::size_t at_percent = pos_ - 1;
                std::string spec = "%";
                while (pos_ < end_ &&
                       std::string_view("-+ #0").find(text()[pos_]) != std::string_view::npos)
                    spec += text()[pos_++];
                while (pos_ < end_ && is_digit(text()[pos_]))
                    spec += text()[pos_++];
                if (at(pos_) == '.') {
                    spec += text()[pos_++];
                    while (pos_ < end_ && is_digit(text()[pos_]))
                        spec += text()[pos_++];
                }
                while (pos_ < end_ &&
                       (text()[pos_] == 'l' || text()[pos_] == 'h' || text()[pos_] == 'L'))
                    ++pos_; // length modifiers: every value is a double here
                const char conversion = at(pos_);
                if (conversion == '%' && spec == "%") {
                    ++pos_;
                    format.text += "%%";
                    continue;
                }
                if (std::string_view("diouxXeEfFgGc").find(conversion) == std::string_view::npos ||
                    conversion == '\0')
                    fail(at_percent, "printf conversion '" + spec +
                                         (conversion ? std::string(1, conversion) : "") +
                                         "' is not one Ramus prints (numbers only: %d %i %o "
                                         "%u %x %X %e %f %g %c, with flags, width, precision)");
                ++pos_;
                if (spec.size() > 12) fail(at_percent, "printf conversion too long");
                format.text += spec;
                format.text += conversion;
                ++conversions;
                continue;
            }
            format.text += c;
        }
        std::uint32_t depth = 0;
        std::uint32_t count = 0;
        for (;;) {
            const auto op = peek_operator();
            if (op == ")") {
                ++pos_;
                break;
            }
            if (op != ",") fail(pos_, "expected ',' or ')' in printf, found " + describe(pos_));
            ++pos_;
            const int value = parse_expression();
            emit(value, b.code, depth, b.deepest);
            ++count;
        }
        if (count != conversions)
            fail(start, "printf's string has " + std::to_string(conversions) +
                            " conversions and is given " + std::to_string(count) + " values");
        if (format.text.size() > 4096) fail(start, "printf's string is too long (4096 bytes)");
        format.arguments = count;
        b.code.push_back({Op::print, static_cast<std::uint32_t>(g_.blocks.formats.size())});
        g_.blocks.formats.push_back(std::move(format));
    }

    // `Define: { array a[n], b[n][m] = { v, ... }; ... }`.
    void define_block(std::size_t open) {
        const std::size_t close = matching_brace(open, end_);
        if (close == std::string::npos) fail(open, "'{' of 'Define:' is never closed");
        const std::size_t saved_end = end_;
        set_range(open + 1, close);
        while (!at_end()) {
            if (at(pos_) == ';') {
                ++pos_;
                continue;
            }
            const std::size_t start = pos_;
            const std::string word(peek_word());
            if (word == "external")
                fail(start, "'external' variables (cpfg's environment) are not supported");
            if (word != "array")
                fail(start, "'Define:' holds 'array' declarations only, found " + describe(start));
            pos_ += 5;
            for (;;) {
                array_declaration();
                skip_spaces();
                if (at(pos_) == ',') {
                    ++pos_;
                    continue;
                }
                break;
            }
            expect(';', "after an array declaration");
        }
        set_range(close + 1, saved_end);
    }
    void array_declaration() {
        const std::string name(peek_word());
        const std::size_t start = pos_;
        if (name.empty()) fail(pos_, "expected the name of an array, found " + describe(pos_));
        if (find_array(name) || find_global(name)) fail(start, "'" + name + "' is declared twice");
        pos_ += name.size();
        ArrayInfo a;
        a.name = name;
        a.base = static_cast<std::uint32_t>(g_.blocks.initial_globals.size());
        std::uint64_t total = 1;
        skip_spaces();
        if (at(pos_) != '[') fail(pos_, "expected '[size]' after the array's name");
        while (skip_spaces(), at(pos_) == '[') {
            ++pos_;
            const std::size_t p = (skip_spaces(), pos_);
            const std::size_t close = find_top(pos_, end_, ']');
            if (close == std::string::npos) fail(p, "expected ']'");
            const std::size_t saved_end = end_;
            set_range(p, close);
            const double size = constant_value("an array size");
            set_range(close + 1, saved_end);
            if (!(size >= 1.0) || size != std::floor(size) || size > max_array_elements)
                fail(p, "an array size must be a whole number from 1 to " +
                            std::to_string(max_array_elements));
            a.dims.push_back(static_cast<std::uint32_t>(size));
            total *= static_cast<std::uint64_t>(size);
            if (total > max_array_elements)
                fail(start, "array '" + name + "' is too large (more than " +
                                std::to_string(max_array_elements) + " elements)");
        }
        if (g_.blocks.initial_globals.size() + total > max_array_elements)
            fail(start,
                 "the arrays hold more than " + std::to_string(max_array_elements) + " elements");
        g_.blocks.initial_globals.resize(g_.blocks.initial_globals.size() + total, 0.0);
        skip_spaces();
        if (at(pos_) == '=') {
            ++pos_;
            skip_spaces();
            if (at(pos_) != '{') fail(pos_, "expected '{ values }' to initialise the array");
            const std::size_t close = matching_brace(pos_, end_);
            if (close == std::string::npos) fail(pos_, "'{' is never closed");
            const std::size_t saved_end = end_;
            std::size_t p = pos_ + 1;
            std::uint64_t k = 0;
            // Values separated by commas; inner braces only group (C's row syntax).
            for (;;) {
                while (p < close && (is_space(text()[p]) || text()[p] == '{' || text()[p] == '}' ||
                                     text()[p] == ','))
                    ++p;
                if (p >= close) break;
                std::size_t e = p;
                int depth = 0;
                while (e < close) {
                    const char c = text()[e];
                    if (c == '(') ++depth;
                    if (c == ')') --depth;
                    if (depth == 0 && (c == ',' || c == '{' || c == '}')) break;
                    ++e;
                }
                if (k >= total)
                    fail(p, "too many values for array '" + name + "' (" + std::to_string(total) +
                                " elements)");
                set_range(p, e);
                g_.blocks.initial_globals[a.base + k++] = constant_value("an array value");
                set_range(e, saved_end);
                p = e;
            }
            set_range(close + 1, saved_end);
        }
        arrays_.push_back(std::move(a));
        g_.blocks.any = true; // expressions may read the array
    }

    // An L-system block `Start: { ... }` and the like.
    void lsystem_block(std::int32_t& block, const std::string& key, std::size_t start) {
        if (block >= 0) fail(start, "a second '" + key + ":' block");
        skip_spaces();
        if (at(pos_) != '{') fail(pos_, "expected '{' after '" + key + ":'");
        slot_names_.clear();
        allow_slots_ = false;
        block = compile_block(pos_, Scope::lsystem);
        if (!at_end()) fail(pos_, "unexpected " + describe(pos_) + " after the block");
    }

    // ---- modules -----------------------------------------------------------------------------
    static bool is_name_char(char c) {
        const auto byte = static_cast<unsigned char>(c);
        return byte > 0x20 && byte < 0x7f && c != '(' && c != ')' && c != ',';
    }

    // Reads a module name at the cursor: one character or an @-name.
    //
    // @-names are cpfg's (cpfg/blackbox.c, call_blackbox): the character after '@' names the
    // function, and only after P, T, G, m, D or b, with no parameters in between, one more
    // character names a subfunction. So `@Of` is `@O` then `f`, `@Ts(0.2)` and `@Di` are one
    // module each, `@D(2)` is `@D` with a parameter. A name that cpfg does not know is read as
    // cpfg reads it (it goes back to just after the '@'): '@' on its own, then the characters as
    // modules of their own, with a warning.
    SymbolId module_name() {
        const std::size_t start = pos_;
        const char c = text()[pos_];
        // ',' outside a parameter list is cpfg's colour decrement module.
        if (c == '(' || c == ')')
            fail(pos_, std::string("unexpected '") + c + "' (expected a module)");
        const auto byte = static_cast<unsigned char>(c);
        if (byte < 0x21 || byte == 0x7f) fail(pos_, "invalid character in a module string");
        ++pos_;
        if (c != '@') return g_.symbols.intern(std::string_view(text()).substr(start, 1));
        const char function = at(pos_);
        if (function != ',' && !is_name_char(function))
            fail(start, "'@' must be followed by the name of a cpfg function (@v, @O, @Ts...), "
                        "found " +
                            describe(pos_));
        std::size_t end = pos_ + 1;
        if (std::string_view("PTGmDb").find(function) != std::string_view::npos &&
            is_name_char(at(end)))
            ++end;
        const std::string_view name = std::string_view(text()).substr(start, end - start);
        static constexpr std::string_view known[] = {
            // one character
            "@o", "@c", "@O", "@v", "@R", "@M", "@L", "@S", "@#", "@!", "@I", "@J", "@;", "@,",
            "@D",
            // a function and its subfunction
            "@bo", "@bc", "@PS", "@PC", "@PD", "@Tx", "@Ti", "@Td", "@Ts", "@Tp", "@Tf", "@Gs",
            "@Gc", "@Ge", "@Gt", "@Gr", "@mo", "@mc", "@Di", "@Dd"};
        if (std::find(std::begin(known), std::end(known), name) != std::end(known)) {
            pos_ = end;
            return g_.symbols.intern(name);
        }
        // cpfg reads `@Z` and `@Y` (left for ilsa) the same way, without a message. (It swallows
        // an unknown subfunction of `@b` and `@P` instead; Ramus splits and warns there too.)
        if (name != "@Z" && name != "@Y")
            warning(start,
                    "'" + std::string(name) +
                        "' is not a cpfg @-name; read as cpfg reads it: '@' on its own, then '" +
                        std::string(name.substr(1)) + "' as ordinary modules");
        return g_.symbols.intern("@");
    }

    // Formal parameters of a predecessor/context module: identifiers.
    std::vector<PatternModule> pattern(std::size_t begin, std::size_t end, std::uint32_t& slot,
                                       bool& has_brackets) {
        set_range(begin, end);
        std::vector<PatternModule> out;
        while (!at_end()) {
            PatternModule m;
            m.symbol = module_name();
            const auto name = g_.symbols.name(m.symbol);
            if (name == "[" || name == "]") has_brackets = true;
            m.first_slot = slot;
            skip_spaces();
            if (at(pos_) == '(') {
                ++pos_;
                for (;;) {
                    skip_spaces();
                    const std::size_t p = pos_;
                    if (!is_ident_start(at(pos_)))
                        fail(pos_, "expected a parameter name, found " + describe(pos_) +
                                       " (predecessor parameters are names, not expressions)");
                    while (is_ident_char(at(pos_)))
                        ++pos_;
                    std::string param = text().substr(p, pos_ - p);
                    for (const auto& [existing, s] : slot_names_)
                        if (existing == param)
                            fail(p,
                                 "parameter '" + param + "' is declared twice in this production");
                    for (const auto& f : function_table)
                        if (param == f.name)
                            fail(p, "'" + param + "' is a function and cannot name a parameter");
                    slot_names_.emplace_back(std::move(param), slot++);
                    ++m.arity;
                    skip_spaces();
                    if (at(pos_) == ',') {
                        ++pos_;
                        continue;
                    }
                    if (at(pos_) == ')') {
                        ++pos_;
                        break;
                    }
                    fail(pos_, "expected ',' or ')' in a parameter list, found " + describe(pos_));
                }
            }
            out.push_back(m);
        }
        return out;
    }

    // Successor or axiom modules with expression parameters.
    template <class Sink>
    void module_string(std::size_t begin, std::size_t end, bool is_axiom, Sink&& sink) {
        set_range(begin, end);
        std::vector<std::uint32_t> params;
        std::size_t surface_column = std::string::npos; // a `~` just before, waiting for its id
        while (!at_end()) {
            const std::size_t start = pos_;
            const SymbolId symbol = module_name();
            params.clear();
            skip_spaces();
            if (at(pos_) == '(') {
                ++pos_;
                if (peek_operator() == ")") fail(pos_, "empty parameter list");
                for (;;) {
                    const int root = parse_expression();
                    params.push_back(compile(root));
                    const auto op = peek_operator();
                    if (op == ",") {
                        ++pos_;
                        continue;
                    }
                    if (op == ")") {
                        ++pos_;
                        break;
                    }
                    fail(pos_, "expected ',' or ')' after a parameter, found " + describe(pos_));
                }
            }
            check_surface(symbol, params.size(), start, surface_column);
            sink(symbol, params);
        }
        if (surface_column != std::string::npos)
            warning(surface_column,
                    is_axiom ? "'~' ends the axiom: it names no surface (write ~l)"
                             : "'~' ends the successor: it takes the surface's name from whatever "
                               "module follows it in the word (write ~l)");
    }

    // cpfg's `~`: the module after it names the surface and carries the scale (docs/grammar.md
    // "Surfaces"). Warns where the source shows a slip; the turtle warns again for words that
    // only derivation puts together. `surface_column` is the column of a `~` waiting for its id.
    void check_surface(SymbolId symbol, std::size_t parameters, std::size_t column,
                       std::size_t& surface_column) {
        const std::string_view name = g_.symbols.name(symbol);
        if (surface_column != std::string::npos) {
            if (name == "[" || name == "]" || name == "{" || name == "}" || name == "%")
                warning(surface_column, "'~' is followed by '" + std::string(name) +
                                            "': it names no surface (write ~l)");
            else if (parameters > 3)
                warning(column, "the surface '" + std::string(name) + "' has " +
                                    std::to_string(parameters) +
                                    " scale parameters; the first three are used (sx, sy, sz)");
            surface_column = std::string::npos;
            return;
        }
        if (name != "~") return;
        if (parameters > 0)
            warning(column, "cpfg's ~ takes no parameters; put the scale on the surface: ~l(2)");
        surface_column = column;
    }

    // ---- statements --------------------------------------------------------------------------
    // Finds `what` at parenthesis depth 0 in [begin, end); npos when absent.
    std::size_t find_top(std::size_t begin, std::size_t end, char what) const {
        int depth = 0;
        for (std::size_t i = begin; i < end; ++i) {
            const char c = text()[i];
            if (c == '(')
                ++depth;
            else if (c == ')')
                --depth;
            else if (c == what && depth == 0)
                return i;
        }
        return std::string::npos;
    }
    // The production arrow (`-->` or `->`): position and length.
    std::pair<std::size_t, std::size_t> find_arrow() const {
        int depth = 0;
        const std::string& t = text();
        for (std::size_t i = 0; i + 1 < t.size(); ++i) {
            const char c = t[i];
            if (c == '(')
                ++depth;
            else if (c == ')')
                --depth;
            else if (depth == 0 && c == '-' && t[i + 1] == '>') {
                if (i > 0 && t[i - 1] == '-') return {i - 1, 3};
                return {i, 2};
            }
        }
        return {std::string::npos, 0};
    }

    void statement() {
        const std::string& t = text();
        set_range(0, t.size());
        skip_spaces();
        if (pos_ >= end_) return;
        const std::size_t start = pos_;

        std::size_t word_end = start;
        while (word_end < t.size() && is_letter(t[word_end]))
            ++word_end;
        const std::string first = lower(std::string_view(t).substr(start, word_end - start));
        if (first == "endlsystem") {
            pos_ = word_end;
            if (!at_end()) fail(pos_, "unexpected text after endlsystem");
            section_ = Section::done;
            return;
        }
        if (first == "homomorphism" || first == "decomposition") {
            pos_ = word_end;
            skip_spaces();
            if (pos_ < end_ && t[pos_] != ':') fail(pos_, "unexpected text after " + first);
            if (section_ == Section::done) fail(start, first + " after endlsystem");
            section_ = first == "homomorphism" ? Section::homomorphism : Section::decomposition;
            auto& set = section_ == Section::homomorphism ? g_.homomorphism : g_.decomposition;
            if (!set.empty())
                warning(start, "a second '" + first +
                                   "' section (its productions are added to the first)");
            return;
        }
        // cpfg's `warnings` / `no warnings` switch its own warnings; Ramus always gives them.
        if (first == "warnings" || first == "no") {
            std::size_t p = word_end;
            if (first == "no") {
                while (p < t.size() && is_space(t[p]))
                    ++p;
                std::size_t e = p;
                while (e < t.size() && is_letter(t[e]))
                    ++e;
                p = lower(std::string_view(t).substr(p, e - p)) == "warnings" ? e
                                                                              : std::string::npos;
            }
            if (p != std::string::npos) {
                set_range(p, t.size());
                if (at_end()) return;
            }
        }

        // `key words: value`
        const std::size_t colon = t.find(':', start);
        std::string key;
        bool key_is_words = false;
        if (colon != std::string::npos) {
            key_is_words = true;
            bool space = false;
            for (std::size_t i = start; i < colon; ++i) {
                const char c = t[i];
                if (is_letter(c)) {
                    if (space && !key.empty()) key += ' ';
                    space = false;
                    key += static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
                } else if (is_space(c)) {
                    space = true;
                } else {
                    key_is_words = false;
                    break;
                }
            }
        }
        if (key_is_words && keyword(key, colon + 1, start)) return;

        const auto [arrow, arrow_length] = find_arrow();
        if (arrow != std::string::npos) return production(start, arrow, arrow_length);

        if (key_is_words && key.size() >= 2 && key.find(' ') != std::string::npos) {
            warning(start, "unknown view command '" + key + ":' ignored");
            return;
        }
        if (key_is_words && key.size() >= 2) {
            warning(start, "unknown statement '" + key + ":' ignored");
            return;
        }
        if (t.compare(start, 2, "//") == 0)
            fail(start, "expected a production or a statement; '//' starts a comment only with "
                        "whitespace after it (here it is two rolls): write '// ' or /* */");
        fail(start, "expected a production 'predecessor --> successor' or a statement such as "
                    "'axiom:'");
    }

    // Statements of the form `key: value`; false when `key` is not one of them.
    bool keyword(const std::string& key, std::size_t value_start, std::size_t start) {
        set_range(value_start, text().size());
        auto view_value = [&](double& field, const char* what) { field = constant_value(what); };
        if (key == "lsystem") {
            skip_spaces(); // the number or name of the L-system is not used
            return true;
        }
        if (key == "seed") {
            if (g_.seed) fail(start, "a second 'seed:' statement");
            g_.seed = integer_value("seed", UINT64_MAX >> 11);
            return true;
        }
        if (key == "derivation length" || key == "derivationlength") { // cpfg: both
            g_.derivation_length =
                static_cast<std::uint32_t>(integer_value("derivation length", UINT32_MAX));
            return true;
        }
        if (key == "maximum depth") {
            const auto depth = integer_value("maximum depth", UINT32_MAX);
            if (section_ == Section::homomorphism)
                g_.homomorphism.max_depth = static_cast<std::uint32_t>(depth);
            else if (section_ == Section::decomposition)
                g_.decomposition.max_depth = static_cast<std::uint32_t>(depth);
            else
                warning(
                    start,
                    "'maximum depth:' outside a homomorphism or decomposition section is ignored");
            return true;
        }
        if (key == "axiom") {
            if (have_axiom_) fail(start, "a second 'axiom:' statement");
            have_axiom_ = true;
            allow_slots_ = false;
            slot_names_.clear();
            used_global_ = false;
            module_string(value_start, text().size(), true,
                          [&](SymbolId symbol, const std::vector<std::uint32_t>& params) {
                              AxiomModule m;
                              m.symbol = symbol;
                              m.params = params;
                              for (auto e : params)
                                  if (g_.expressions[e].random) g_.axiom_random = true;
                              g_.axiom_source.push_back(std::move(m));
                          });
            g_.axiom_globals = used_global_;
            return true;
        }
        if (key == "ignore" || key == "consider") {
            const bool ignore = key == "ignore";
            if ((ignore && have_consider_) || (!ignore && have_ignore_))
                fail(start, "'ignore:' and 'consider:' cannot both be given");
            (ignore ? have_ignore_ : have_consider_) = true;
            while (!at_end()) {
                const std::size_t p = pos_;
                const SymbolId s = module_name();
                const auto name = g_.symbols.name(s);
                if (name == "[" || name == "]") {
                    warning(p, std::string("'") + std::string(name) + "' cannot be " +
                                   (ignore ? "ignored" : "considered") +
                                   ": brackets always delimit branches");
                    continue;
                }
                skip_spaces();
                if (at(pos_) == '(')
                    fail(pos_, "'" + key + ":' lists module names without parameters");
                context_list_.push_back(s);
            }
            return true;
        }
        static constexpr std::string_view view_commands[] = {"angle increment",
                                                             "angle factor",
                                                             "initial line width",
                                                             "line width increment",
                                                             "initial color",
                                                             "color increment",
                                                             "tropism"};
        for (std::string_view command : view_commands)
            if (key == command) inline_view_commands_.push_back({std::string(key), line_index_});
        if (key == "angle increment")
            return view_value(g_.turtle.angle_increment, "angle increment"), true;
        if (key == "angle factor") {
            const std::size_t p = (skip_spaces(), pos_);
            const double factor = constant_value("angle factor");
            if (!(factor != 0.0) || !std::isfinite(factor)) fail(p, "angle factor must not be 0");
            g_.turtle.angle_increment = 360.0 / factor;
            return true;
        }
        if (key == "initial line width")
            return view_value(g_.turtle.initial_width, "initial line width"), true;
        if (key == "line width increment")
            return view_value(g_.turtle.width_increment, "line width increment"), true;
        if (key == "width scale") return view_value(g_.turtle.width_scale, "width scale"), true;
        // cpfg's `initial color: front [back]` and `color increment: n` (whole numbers; the back
        // colour, for `@;` and `@,`, is read and not used).
        if (key == "initial color" || key == "color increment") {
            const bool initial = key == "initial color";
            const std::uint32_t value = colour_number(key.c_str());
            if (initial && !at_end()) (void)colour_number(key.c_str());
            skip_spaces();
            if (!at_end()) fail(pos_, "unexpected " + describe(pos_) + " in " + key);
            (initial ? g_.turtle.initial_colour : g_.turtle.colour_increment) = value;
            return true;
        }
        if (key == "tropism") {
            tropism(value_start);
            return true;
        }
        if (key == "start") return lsystem_block(g_.blocks.start, "Start", start), true;
        if (key == "end") return lsystem_block(g_.blocks.end, "End", start), true;
        if (key == "starteach" || key == "start each")
            return lsystem_block(g_.blocks.start_each, "StartEach", start), true;
        if (key == "endeach" || key == "end each")
            return lsystem_block(g_.blocks.end_each, "EndEach", start), true;
        if (key == "define") {
            skip_spaces();
            if (at(pos_) != '{') fail(pos_, "expected '{' after 'Define:'");
            define_block(pos_);
            if (!at_end()) fail(pos_, "unexpected " + describe(pos_) + " after the block");
            return true;
        }
        return false;
    }

    // A colour index or step: a whole number from 0 to 255 at the cursor.
    std::uint32_t colour_number(const char* what) {
        skip_spaces();
        const std::size_t p = pos_;
        std::uint32_t v = 0;
        const char* first = text().data() + pos_;
        const auto r = std::from_chars(first, text().data() + end_, v);
        if (r.ec != std::errc() || v > 255 || (r.ptr < text().data() + end_ && *r.ptr == '.'))
            fail(p, std::string(what) + " must be a whole number from 0 to 255");
        pos_ = static_cast<std::size_t>(r.ptr - text().data());
        return v;
    }

    // `tropism: T: x y z E: e` (either part optional, commas allowed between the numbers).
    void tropism(std::size_t begin) {
        const std::string& t = text();
        std::size_t p = begin;
        auto skip = [&] {
            while (p < t.size() && (is_space(t[p]) || t[p] == ','))
                ++p;
        };
        auto number = [&]() {
            skip();
            double v = 0.0;
            const char* first = t.data() + p;
            if (p < t.size() && t[p] == '+') ++first;
            const auto r = std::from_chars(first, t.data() + t.size(), v);
            if (r.ec != std::errc()) fail(p, "expected a number in 'tropism:'");
            p = static_cast<std::size_t>(r.ptr - t.data());
            return v;
        };
        bool any = false;
        for (;;) {
            skip();
            if (p >= t.size()) break;
            const char c = t[p];
            if ((c == 'T' || c == 't') && p + 1 < t.size() && t[p + 1] == ':') {
                p += 2;
                for (double& v : g_.turtle.tropism)
                    v = number();
                any = true;
            } else if ((c == 'E' || c == 'e') && p + 1 < t.size() && t[p + 1] == ':') {
                p += 2;
                g_.turtle.tropism_elasticity = number();
                any = true;
            } else {
                fail(p, "expected 'T: x y z' or 'E: e' in 'tropism:'");
            }
        }
        if (!any) fail(begin, "expected 'T: x y z E: e' after 'tropism:'");
    }

    void production(std::size_t start, std::size_t arrow, std::size_t arrow_length) {
        if (section_ == Section::done) fail(start, "production after endlsystem");
        ProductionSet& set = section_ == Section::main           ? g_.main
                             : section_ == Section::homomorphism ? g_.homomorphism
                                                                 : g_.decomposition;
        const std::string& t = text();
        Production p;
        const SourceLine& here = source_.lines[line_index_];
        p.line = static_cast<int>(
            here.piece_count == 0 ? 0 : source_.pieces[here.first_piece].place.line + 1);
        slot_names_.clear();
        allow_slots_ = true;
        allow_random_ = true;

        // Head: [lc <] pred [> rc] [: condition]
        const std::size_t head_end = arrow;
        const std::size_t colon = find_top(start, head_end, ':');
        const std::size_t pattern_end = colon == std::string::npos ? head_end : colon;
        const std::size_t lt = find_top(start, pattern_end, '<');
        const std::size_t strict_begin = lt == std::string::npos ? start : lt + 1;
        const std::size_t gt = find_top(strict_begin, pattern_end, '>');
        const std::size_t strict_end = gt == std::string::npos ? pattern_end : gt;
        std::uint32_t slot = 0;
        bool brackets = false;
        if (lt != std::string::npos) {
            p.left = pattern(start, lt, slot, brackets);
            if (brackets) fail(start, "brackets are not supported in a left context");
            if (p.left.empty()) fail(lt, "empty left context before '<'");
        }
        p.strict = pattern(strict_begin, strict_end, slot, brackets);
        if (p.strict.empty()) {
            set_range(strict_begin, strict_end);
            skip_spaces();
            fail(pos_, "the production has no predecessor");
        }
        if (gt != std::string::npos) {
            bool right_brackets = false;
            p.right = pattern(gt + 1, pattern_end, slot, right_brackets);
            p.right_has_brackets = right_brackets;
            if (p.right.empty()) fail(gt, "empty right context after '>'");
        }
        p.slot_count = slot;
        p.first_local = slot;
        next_slot_ = slot;
        if (colon != std::string::npos) {
            // `: {pre} condition {post}` (cpfg): either block may be absent.
            set_range(colon + 1, head_end);
            skip_spaces();
            bool blocks = false;
            if (at(pos_) == '{') {
                p.pre_block = compile_block(pos_, Scope::production);
                blocks = true;
            }
            const std::size_t condition_begin = pos_;
            std::size_t condition_end = head_end;
            for (std::size_t i = condition_begin, depth = 0; i < head_end; ++i) {
                const char c = text()[i];
                if (c == '(') ++depth;
                if (c == ')' && depth > 0) --depth;
                if (c == '{' && depth == 0) {
                    condition_end = i;
                    break;
                }
            }
            set_range(condition_begin, condition_end);
            skip_spaces();
            if (at(pos_) == '*' && (set_range(pos_ + 1, condition_end), at_end())) {
                // `*`: no condition
            } else {
                set_range(condition_begin, condition_end);
                if (at_end()) {
                    if (!blocks && condition_end == head_end)
                        fail(pos_, "empty condition (write '*' for none)");
                } else {
                    p.condition = static_cast<std::int32_t>(
                        compile(parse_segment_expression("the condition")));
                }
            }
            if (condition_end < head_end) {
                set_range(condition_end, head_end);
                p.post_block = compile_block(condition_end, Scope::production);
                if (!at_end())
                    fail(pos_, "unexpected " + describe(pos_) +
                                   " after the block (the arrow "
                                   "'-->' comes next)");
            }
            p.slot_count = next_slot_;
        }

        // Tail: successor [: probability]
        const std::size_t tail = arrow + arrow_length;
        const std::size_t prob = find_top(tail, t.size(), ':');
        const std::size_t succ_end = prob == std::string::npos ? t.size() : prob;
        set_range(tail, succ_end);
        skip_spaces();
        bool empty_successor = false;
        if (at(pos_) == '*') {
            const std::size_t star = pos_;
            set_range(star + 1, succ_end);
            empty_successor = at_end();
        }
        if (!empty_successor) {
            module_string(tail, succ_end, false,
                          [&](SymbolId symbol, const std::vector<std::uint32_t>& params) {
                              SuccessorModule m;
                              m.symbol = symbol;
                              m.first_param = static_cast<std::uint32_t>(p.successor_params.size());
                              m.count = static_cast<std::uint32_t>(params.size());
                              p.successor_params.insert(p.successor_params.end(), params.begin(),
                                                        params.end());
                              p.successor.push_back(m);
                          });
        }
        p.successor_param_total = static_cast<std::uint32_t>(p.successor_params.size());
        if (prob != std::string::npos) {
            set_range(prob + 1, t.size());
            if (at_end()) fail(pos_, "expected a probability after ':'");
            p.probability =
                static_cast<std::int32_t>(compile(parse_segment_expression("the probability")));
        }
        set.productions.push_back(std::move(p));
    }

    // ---- after the last line -----------------------------------------------------------------
    void index(ProductionSet& set, bool stochastic) {
        const std::size_t n = g_.symbols.size();
        set.index_first.assign(n, 0);
        set.index_count.assign(n, 0);
        set.certain_length.assign(n, 1);
        set.certain_arity.assign(n, 0);
        for (const auto& p : set.productions)
            ++set.index_count[p.strict[0].symbol];
        std::uint32_t total = 0;
        for (std::size_t s = 0; s < n; ++s) {
            set.index_first[s] = total;
            total += set.index_count[s];
            set.max_candidates = std::max(set.max_candidates, set.index_count[s]);
        }
        set.index_list.assign(total, 0);
        std::vector<std::uint32_t> fill(set.index_first);
        for (std::size_t i = 0; i < set.productions.size(); ++i) {
            const auto& p = set.productions[i];
            set.index_list[fill[p.strict[0].symbol]++] = static_cast<std::uint32_t>(i);
            if (!p.context_free()) set.has_context = true;
            g_.max_slots = std::max(g_.max_slots, p.slot_count);
        }
        for (std::size_t s = 0; s < n; ++s) {
            if (set.index_count[s] == 0) continue;
            const auto& p = set.productions[set.index_list[set.index_first[s]]];
            const bool alone = set.index_count[s] == 1;
            if (p.context_free() && p.strict.size() == 1 && p.condition < 0 &&
                (alone || !stochastic)) {
                set.certain_length[s] = static_cast<std::int32_t>(p.successor.size());
                set.certain_arity[s] = p.strict[0].arity;
            } else {
                set.certain_length[s] = -1;
            }
        }
    }

    void finish() {
        if (!have_axiom_) {
            Diagnostic d;
            d.file = g_.filename;
            d.message = "the grammar has no 'axiom:'";
            errors_.push_back(std::move(d));
        }
        if (!errors_.empty()) return;
        bool weighted = false;
        for (const auto* set : {&g_.main, &g_.homomorphism, &g_.decomposition})
            for (const auto& p : set->productions)
                if (p.probability >= 0) weighted = true;
        g_.stochastic = g_.seed.has_value() || weighted;
        index(g_.main, g_.stochastic);
        index(g_.homomorphism, g_.stochastic);
        index(g_.decomposition, g_.stochastic);
        g_.context_skip.assign(g_.symbols.size(), have_consider_ ? 1 : 0);
        for (SymbolId s : context_list_)
            g_.context_skip[s] = have_consider_ ? 0 : 1;
        auto find = [&](std::string_view name) {
            const auto id = g_.symbols.find(name);
            return id ? *id : no_symbol;
        };
        g_.open = find("[");
        g_.close = find("]");
        g_.cut = find("%");
        if (g_.open != no_symbol) g_.context_skip[g_.open] = 0;
        if (g_.close != no_symbol) g_.context_skip[g_.close] = 0;
        // The axiom with the default stream (derive re-evaluates it when it draws numbers).
        // (Global variables have the values `Define:` gives them; derive runs `Start:` first.)
        const ViewScope view_scope(g_);
        Random random(g_.seed.value_or(default_seed));
        std::vector<double> stack(g_.max_stack + 1), values;
        std::vector<double> globals(g_.blocks.initial_globals);
        BlockState state;
        state.globals = globals.data();
        state.grammar = &g_;
        for (const auto& m : g_.axiom_source) {
            values.clear();
            for (auto e : m.params)
                values.push_back(
                    evaluate(g_, g_.expressions[e], nullptr, random, stack.data(), &state));
            g_.axiom.push(m.symbol, values);
        }
    }

    std::vector<Diagnostic>* warnings_;
    Limits limits_;
    Source source_;
    std::vector<Diagnostic> errors_;
    GrammarData g_;
    std::vector<std::pair<std::string, std::uint32_t>> slot_names_;
    std::vector<std::pair<std::string, std::uint32_t>> globals_; // variables of L-system blocks
    std::vector<ArrayInfo> arrays_;
    Scope scope_ = Scope::none;
    std::uint32_t next_slot_ = 0; // the next local of the production being parsed
    bool used_global_ = false;    // the expressions parsed since it was cleared read a global
    std::vector<int> balances_;   // per source line, '{' minus '}' (join_block_lines)
    std::vector<SymbolId> context_list_;
    std::vector<InlineViewCommand> inline_view_commands_; // for apply_view_settings
    std::vector<Node> nodes_;
    std::size_t line_index_ = 0;
    const std::string* text_ = nullptr;
    std::size_t pos_ = 0, end_ = 0;
    std::uint32_t depth_ = 0;
    bool allow_slots_ = false, allow_random_ = true;
    bool have_axiom_ = false, have_ignore_ = false, have_consider_ = false;
    Section section_ = Section::main;
};

} // namespace
} // namespace detail

Grammar Grammar::parse(std::string_view text, std::string_view filename,
                       std::vector<Diagnostic>* warnings, const Limits& limits,
                       const SourceOptions& options) {
    detail::Parser parser(text, filename, warnings, limits, options);
    return Grammar(std::make_shared<const detail::GrammarData>(parser.run()));
}

const SymbolTable& Grammar::symbols() const {
    return data_->symbols;
}
const TurtleSettings& Grammar::turtle() const {
    return data_->turtle;
}
const Word& Grammar::axiom() const {
    return data_->axiom;
}
std::uint32_t Grammar::derivation_length() const {
    return data_->derivation_length;
}
std::optional<std::uint64_t> Grammar::seed() const {
    return data_->seed;
}
bool Grammar::stochastic() const {
    return data_->stochastic;
}
bool Grammar::has_homomorphism() const {
    return !data_->homomorphism.empty();
}
bool Grammar::has_decomposition() const {
    return !data_->decomposition.empty();
}
const View* Grammar::view() const {
    return data_->view.get();
}

} // namespace ramus
