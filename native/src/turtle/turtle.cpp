#include "ramus/turtle.hpp"

#include "turtle/polygons.hpp"
#include "turtle/word_warnings.hpp"

#include <glm/geometric.hpp>

#include <array>
#include <cmath>
#include <optional>
#include <string>

namespace ramus {

namespace {

enum class Action : std::uint8_t {
    none,
    draw,                 // F G
    move,                 // f g
    turn_left,            // +
    turn_right,           // -
    pitch_down,           // &
    pitch_up,             // ^
    roll_left,            // /
    roll_right,           // '\'
    turn_around,          // |
    level,                // $ @v
    push,                 // [
    pop,                  // ]
    set_width_or_thinner, // !
    set_width_or_wider,   // #
    tropism,              // @Ts
    sphere,               // @O
    disc,                 // @c @o
    instance,             // ~
    polygon_open,         // {
    polygon_close,        // }
    polygon_vertex,       // .
    colour_up,            // ; ' (ABOP prints cpfg's ; as ')
    colour_down,          // ,
    cylinder_start,       // @Gs
    cylinder_point,       // @Gc @Ge (@Ge also ends the cylinder)
    cylinder_tangents,    // @Gt
    cylinder_radius,      // @Gr (not supported: warned)
    move_to,              // @M
    set_heading,          // @R
    texture,              // @Tx(id): the texture id nodes and instances carry
    not_drawn,            // cpfg @-names Ramus reads but does not draw (warned)
};

std::vector<Action> action_table(const SymbolTable& symbols) {
    static constexpr std::array<std::pair<const char*, Action>, 58> names{{
        {"F", Action::draw},
        {"G", Action::draw},
        {"f", Action::move},
        {"g", Action::move},
        {"+", Action::turn_left},
        {"-", Action::turn_right},
        {"&", Action::pitch_down},
        {"^", Action::pitch_up},
        {"/", Action::roll_left},
        {"\\", Action::roll_right},
        {"|", Action::turn_around},
        {"$", Action::level},
        {"@v", Action::level},
        {"[", Action::push},
        {"]", Action::pop},
        {"!", Action::set_width_or_thinner},
        {"#", Action::set_width_or_wider},
        {"@Ts", Action::tropism},
        {"@O", Action::sphere},
        {"@c", Action::disc},
        {"@o", Action::disc},
        {"~", Action::instance},
        {"{", Action::polygon_open},
        {"}", Action::polygon_close},
        {".", Action::polygon_vertex},
        {";", Action::colour_up},
        {"'", Action::colour_up},
        {",", Action::colour_down},
        {"@Gs", Action::cylinder_start},
        {"@Gc", Action::cylinder_point},
        {"@Ge", Action::cylinder_point},
        {"@Gt", Action::cylinder_tangents},
        {"@Gr", Action::cylinder_radius},
        {"@M", Action::move_to},
        {"@R", Action::set_heading},
        // The rest of cpfg's @-names (ramus' parser knows them all): labels, contours, texture,
        // scale, object and display modules draw nothing in Ramus.
        {"@L", Action::not_drawn},
        {"@S", Action::not_drawn},
        {"@#", Action::not_drawn},
        {"@!", Action::not_drawn},
        {"@I", Action::not_drawn},
        {"@J", Action::not_drawn},
        {"@;", Action::not_drawn},
        {"@,", Action::not_drawn},
        {"@D", Action::not_drawn},
        {"@bo", Action::not_drawn},
        {"@bc", Action::not_drawn},
        {"@PS", Action::not_drawn},
        {"@PC", Action::not_drawn},
        {"@PD", Action::not_drawn},
        {"@Tx", Action::texture},
        {"@Ti", Action::not_drawn},
        {"@Td", Action::not_drawn},
        {"@Tp", Action::not_drawn},
        {"@Tf", Action::not_drawn},
        {"@mo", Action::not_drawn},
        {"@mc", Action::not_drawn},
        {"@Di", Action::not_drawn},
        {"@Dd", Action::not_drawn},
    }};
    std::vector<Action> table(symbols.size(), Action::none);
    for (const auto& [name, action] : names)
        if (auto id = symbols.find(name)) table[*id] = action;
    return table;
}

// The modules that record a polygon vertex while a polygon is open (cpfg): F, f and `.`; G and g
// move the same way but never record.
std::vector<bool> vertex_table(const SymbolTable& symbols) {
    std::vector<bool> table(symbols.size(), false);
    for (const char* name : {"F", "f", "."})
        if (auto id = symbols.find(name)) table[*id] = true;
    return table;
}

// sin and cos of an angle in degrees, exact at multiples of 90 so that `+(90)` and `|` leave an
// orthonormal frame with exact zeros.
void sincos_degrees(double degrees, double& s, double& c) {
    const double reduced = std::fmod(degrees, 360.0);
    const double quarter = reduced / 90.0;
    if (quarter == std::floor(quarter)) {
        static constexpr double sines[4] = {0, 1, 0, -1};
        const int k = (static_cast<int>(quarter) % 4 + 4) % 4;
        s = sines[k];
        c = sines[(k + 1) % 4];
        return;
    }
    const double radians = reduced * (3.14159265358979323846 / 180.0);
    s = std::sin(radians);
    c = std::cos(radians);
}

struct Frame {
    glm::dvec3 heading{0.0, 0.0, 1.0}, left{-1.0, 0.0, 0.0}, up{0.0, -1.0, 0.0};

    // Right-handed rotation of the two axes `a`, `b` (with a x b along the rotation axis):
    // a' = a cos + b sin, b' = b cos - a sin.
    static void rotate_pair(glm::dvec3& a, glm::dvec3& b, double degrees) {
        double s, c;
        sincos_degrees(degrees, s, c);
        const glm::dvec3 a0 = a;
        a = a0 * c + b * s;
        b = b * c - a0 * s;
    }
    // R(U, angle): H turns toward L (U x H = L).
    void turn(double degrees) { rotate_pair(heading, left, degrees); }
    // R(L, angle): H turns toward -U (L x H = -U), i.e. pitches down.
    void pitch(double degrees) { rotate_pair(up, heading, degrees); }
    // R(H, angle): L turns toward U (H x L = U).
    void roll(double degrees) { rotate_pair(left, up, degrees); }

    void orthonormalize() {
        heading = glm::normalize(heading);
        left = glm::normalize(left - glm::dot(left, heading) * heading);
        up = glm::cross(heading, left);
    }
};

// A generalized cylinder being drawn (cpfg's @Gs ... @Gc ... @Ge, docs/grammar.md): its last
// control point and the skeleton node at it. Part of the turtle's state, so `[ ]` keep it.
struct Cylinder {
    bool open = false;
    glm::dvec3 position{0.0}, heading{0.0, 0.0, 1.0}, left{-1.0, 0.0, 0.0};
    double radius = 0.0;
    NodeId node = no_node;
    // The tangents' lengths, as multiples of the distance between the control points (@Gt).
    double start_tangent = 1.2, end_tangent = 1.2;
};

struct State {
    glm::dvec3 position{0.0};
    Frame frame;
    double width = 1.0;
    double elasticity = 0.0;
    // The node the next segment starts from; when negative, -1 - index into `pending_roots`:
    // a piece whose root node is made only once a segment is drawn from it.
    NodeId current = -1;
    std::uint32_t depth = 0;
    std::uint32_t colour = Polygon::default_colour; // colour index, 0..255 (cpfg's colormap)
    std::uint32_t texture = 0;                      // @Tx(id): carried, not drawn (0: none)
    Cylinder cylinder;
};

// cpfg keeps the colour index within its 256-entry colormap: indices wrap modulo 256.
std::uint32_t wrap_colour(double index) {
    const double wrapped = std::fmod(std::trunc(index), 256.0);
    return static_cast<std::uint32_t>(wrapped < 0 ? wrapped + 256.0 : wrapped);
}

struct PendingRoot {
    NodeId node = no_node;
    glm::dvec3 position{0.0};
    std::uint32_t depth = 0;
};

void check_node_limit(std::size_t nodes, std::uint64_t max_nodes) {
    if (nodes >= max_nodes)
        throw LimitError("nodes in the skeleton", max_nodes,
                         "raise the limit with --max-nodes (Python: max_nodes=)", "max_nodes");
}

double parameter_or(std::span<const double> params, double fallback) {
    return params.empty() ? fallback : params[0];
}

bool finite(const glm::dvec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// The modules that cannot name a surface after `~`: brackets, polygon braces and the cut.
std::vector<bool> no_surface_table(const SymbolTable& symbols) {
    std::vector<bool> table(symbols.size(), false);
    for (const char* name : {"[", "]", "{", "}", "%"})
        if (auto id = symbols.find(name)) table[*id] = true;
    return table;
}

// The scale a surface module's parameters give (cpfg): none -> 1, one or two -> uniform (the
// first), three or more -> per axis (the first three).
glm::dvec3 surface_scale(std::span<const double> params) {
    if (params.empty()) return glm::dvec3(1.0);
    if (params.size() < 3) return glm::dvec3(params[0]);
    return {params[0], params[1], params[2]};
}

// The query modules of a word (answer_queries): the `?` symbol and the letters after it that
// ask for a vector, and the answers taken while interpreting.
struct Queries {
    enum Kind { none, position, heading, up, left };
    SymbolId question = 0;
    std::vector<Kind> kind_of; // per symbol: what the letter after `?` asks for
    struct Answer {
        std::size_t module; // the letter's index in the word
        glm::dvec3 value;
    };
    std::vector<Answer> answers;

    // Whether module i is a `?` whose next module asks a question.
    Kind asked_at(const Word& word, std::size_t i) const {
        if (word.symbol(i) != question || i + 1 >= word.size()) return none;
        const SymbolId letter = word.symbol(i + 1);
        return letter < kind_of.size() ? kind_of[letter] : none;
    }
};

std::optional<Queries> queries_of(const SymbolTable& symbols) {
    const auto question = symbols.find("?");
    if (!question) return std::nullopt;
    Queries q;
    q.question = *question;
    q.kind_of.assign(symbols.size(), Queries::none);
    bool any = false;
    for (const auto& [name, kind] : {std::pair{"P", Queries::position},
                                     {"H", Queries::heading},
                                     {"U", Queries::up},
                                     {"L", Queries::left}})
        if (const auto id = symbols.find(name)) {
            q.kind_of[*id] = kind;
            any = true;
        }
    if (!any) return std::nullopt;
    return q;
}

Skeleton interpret_word(const Word& drawn, const SymbolTable& symbols,
                        const TurtleSettings& settings, const InterpretOptions& options,
                        Queries* queries);

} // namespace

Skeleton interpret(const Word& drawn, const SymbolTable& symbols, const TurtleSettings& settings,
                   const InterpretOptions& options) {
    return interpret_word(drawn, symbols, settings, options, nullptr);
}

std::size_t answer_queries(Word& word, const SymbolTable& symbols, const TurtleSettings& settings,
                           const InterpretOptions& options) {
    std::optional<Queries> queries = queries_of(symbols);
    if (!queries) return 0;
    bool asked = false;
    for (std::size_t i = 0; i + 1 < word.size() && !asked; ++i)
        asked = queries->asked_at(word, i) != Queries::none;
    if (!asked) return 0;
    InterpretOptions quiet = options;
    quiet.warnings = nullptr; // the drawing's warnings come once, from the real interpretation
    interpret_word(word, symbols, settings, quiet, &*queries);
    for (const Queries::Answer& answer : queries->answers) {
        const std::span<double> params = word.writable_params(answer.module);
        for (std::size_t k = 0; k < params.size() && k < 3; ++k)
            params[k] = answer.value[static_cast<glm::length_t>(k)];
    }
    return queries->answers.size();
}

namespace {

Skeleton interpret_word(const Word& drawn, const SymbolTable& symbols,
                        const TurtleSettings& settings, const InterpretOptions& options,
                        Queries* queries) {
    const std::vector<Action> actions = action_table(symbols);
    const std::vector<bool> records_vertex = vertex_table(symbols);
    const double width_scale = options.width_scale.value_or(settings.width_scale);
    const double delta = settings.angle_increment;
    const glm::dvec3 tropism_vector(settings.tropism[0], settings.tropism[1], settings.tropism[2]);

    // Count the segments first: the node limit is checked before any memory is committed.
    std::size_t segments = 0, instances = 0;
    for (SymbolId s : drawn.symbols()) {
        if (s >= actions.size()) continue;
        const Action a = actions[s];
        segments += a == Action::draw;
        instances += a == Action::instance || a == Action::sphere || a == Action::disc;
    }
    const std::uint64_t worst_case_nodes = 2 * static_cast<std::uint64_t>(segments) + 1;
    if (segments > options.max_nodes)
        throw LimitError("nodes in the skeleton", options.max_nodes,
                         "the word draws " + std::to_string(segments) +
                             " segments; raise the limit with --max-nodes (Python: max_nodes=)",
                         "max_nodes");
    // Checked before the instances are reserved: a word of millions of `~l` would otherwise
    // commit gigabytes here.
    if (instances > options.limits.max_instances)
        throw LimitError("instances (~x, @O, @c, @o) in the skeleton", options.limits.max_instances,
                         "the word draws " + std::to_string(instances) +
                             " instances; raise the limit with --max-instances (Python: "
                             "max_instances=)",
                         "max_instances");
    // Each drawn segment adds a node, each piece one root on top.

    Skeleton skeleton;
    const std::size_t reserve =
        static_cast<std::size_t>(std::min<std::uint64_t>(worst_case_nodes, options.max_nodes + 1));
    for (auto* v : {&skeleton.position, &skeleton.heading, &skeleton.left, &skeleton.up,
                    &skeleton.contour_normal})
        v->reserve(reserve);

    skeleton.instances.reserve(instances);
    std::vector<PendingRoot> pending_roots{PendingRoot{}};
    std::vector<std::uint32_t> node_depth; // bracket depth at which each node was drawn
    node_depth.reserve(reserve);
    std::vector<State> stack;
    State state;
    state.width =
        std::isfinite(settings.initial_width) ? std::max(settings.initial_width, 0.0) : 1.0;
    state.elasticity =
        std::isfinite(settings.tropism_elasticity) ? settings.tropism_elasticity : 0.0;

    auto start_piece = [&] {
        pending_roots.push_back(PendingRoot{no_node, state.position, state.depth});
        state.current = -static_cast<NodeId>(pending_roots.size());
    };
    // The node of the turtle's last segment (no_node before the piece's first segment).
    auto last_node = [&] {
        return state.current >= 0
                   ? state.current
                   : pending_roots[static_cast<std::size_t>(-1 - state.current)].node;
    };
    auto radius_of = [&](double width) { return std::max(width, 0.0) * 0.5 * width_scale; };
    // The node the turtle stands on; a piece that has none yet gets its root here.
    auto standing_node = [&] {
        if (state.current >= 0) return state.current;
        PendingRoot& root = pending_roots[static_cast<std::size_t>(-1 - state.current)];
        if (root.node == no_node) {
            check_node_limit(skeleton.size(), options.max_nodes);
            root.node = skeleton.add_node(no_node, root.position, state.frame.heading,
                                          state.frame.left, state.frame.up, radius_of(state.width),
                                          0, state.colour, state.texture);
            node_depth.push_back(root.depth);
        }
        return root.node;
    };
    // A generalized cylinder's segment from its last control point to the turtle (cpfg: a
    // cubic Hermite curve whose end tangents are the headings at the two points, each as long
    // as the points' distance times its coefficient), as `strips` skeleton segments continuing
    // the cylinder's node, their radii linear in the curve parameter between the two widths.
    auto add_cylinder_segment = [&](std::uint64_t strips) {
        Cylinder& c = state.cylinder;
        const glm::dvec3 p0 = c.position, p1 = state.position;
        const double distance = glm::length(p1 - p0), r1 = radius_of(state.width);
        if (distance > 1e-9) {
            const glm::dvec3 t0 = c.heading * (distance * c.start_tangent);
            const glm::dvec3 t1 = state.frame.heading * (distance * c.end_tangent);
            glm::dvec3 left = c.left;
            NodeId node = c.node;
            for (std::uint64_t k = 1; k <= strips; ++k) {
                const double t = static_cast<double>(k) / static_cast<double>(strips);
                const double t2 = t * t, t3 = t2 * t;
                const glm::dvec3 position = (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + t) * t0 +
                                            (3 * t2 - 2 * t3) * p1 + (t3 - t2) * t1;
                const glm::dvec3 velocity = (6 * t2 - 6 * t) * p0 + (3 * t2 - 4 * t + 1) * t0 +
                                            (6 * t - 6 * t2) * p1 + (3 * t2 - 2 * t) * t1;
                const double speed = glm::length(velocity);
                const glm::dvec3 heading =
                    speed > 1e-12 && std::isfinite(speed) ? velocity / speed : state.frame.heading;
                // The frame carried along: the last left made perpendicular to the heading.
                glm::dvec3 side = left - glm::dot(left, heading) * heading;
                if (glm::length(side) < 1e-9) side = glm::cross(state.frame.up, heading);
                if (glm::length(side) < 1e-9) side = state.frame.left;
                left = glm::normalize(side);
                check_node_limit(skeleton.size(), options.max_nodes);
                const auto p = static_cast<std::size_t>(node);
                const std::uint32_t order =
                    skeleton.branch_order[p] + (state.depth > node_depth[p] ? 1u : 0u);
                node = skeleton.add_node(node, position, heading, left, glm::cross(heading, left),
                                         c.radius + (r1 - c.radius) * t, order, state.colour,
                                         state.texture);
                node_depth.push_back(state.depth);
            }
            c.node = node;
            c.left = left;
        }
        c.position = p1;
        c.heading = state.frame.heading;
        c.radius = r1;
        // A turtle that came here with f (no node of its own) goes on from the cylinder's end.
        if (state.current < 0 &&
            pending_roots[static_cast<std::size_t>(-1 - state.current)].node == no_node)
            state.current = c.node;
    };
    detail::WordWarnings cylinder_warnings(drawn, symbols, options.warnings, "cylinder");
    detail::WordWarnings drawing_warnings(drawn, symbols, options.warnings, "module");
    const std::optional<SymbolId> cylinder_end = symbols.find("@Ge");
    detail::PolygonRecorder polygons(drawn, symbols, options.limits.max_polygons, options.warnings);
    detail::WordWarnings surface_warnings(drawn, symbols, options.warnings, "surface");
    const std::vector<bool> names_no_surface = no_surface_table(symbols);
    auto add_instance = [&](std::string surface, const glm::dvec3& scale, std::size_t module) {
        Instance instance;
        instance.surface = std::move(surface);
        instance.scale = scale;
        instance.position = state.position;
        instance.heading = state.frame.heading;
        instance.left = state.frame.left;
        instance.up = state.frame.up;
        instance.colour = state.colour;
        instance.texture = state.texture;
        instance.module = module;
        instance.node = last_node();
        skeleton.instances.push_back(std::move(instance));
    };
    state.colour = wrap_colour(static_cast<double>(settings.initial_colour));

    for (std::size_t i = 0; i < drawn.size(); ++i) {
        if ((i & 4095) == 0 && options.control.cancelled()) throw CancelledError();
        const SymbolId symbol = drawn.symbol(i);
        if (queries != nullptr) {
            const Queries::Kind kind = queries->asked_at(drawn, i);
            if (kind != Queries::none)
                queries->answers.push_back({i + 1, kind == Queries::position  ? state.position
                                                   : kind == Queries::heading ? state.frame.heading
                                                   : kind == Queries::up      ? state.frame.up
                                                                              : state.frame.left});
        }
        const Action action = symbol < actions.size() ? actions[symbol] : Action::none;
        if (action == Action::none) continue;
        const auto params = drawn.params(i);
        const double angle = parameter_or(params, delta);
        const bool angle_ok = std::isfinite(angle);

        switch (action) {
        case Action::none:
            break;
        case Action::draw: {
            double length = parameter_or(params, 1.0);
            if (!std::isfinite(length)) length = 0.0;
            if (std::abs(length) <= 1e-9) break;
            // Tropism (ABOP 2.8): bend H toward T by elasticity * |H x T| about H x T.
            if (state.elasticity != 0.0) {
                const glm::dvec3 axis = glm::cross(state.frame.heading, tropism_vector);
                const double torque = glm::length(axis);
                if (torque > 1e-12 && std::isfinite(torque)) {
                    const double degrees =
                        state.elasticity * torque * (180.0 / 3.14159265358979323846);
                    // Rotating about H x T turns H toward T: apply it to the whole frame.
                    const glm::dvec3 k = axis / torque;
                    double s, c;
                    sincos_degrees(degrees, s, c);
                    auto rotate = [&](const glm::dvec3& v) {
                        return v * c + glm::cross(k, v) * s + k * glm::dot(k, v) * (1.0 - c);
                    };
                    state.frame.heading = rotate(state.frame.heading);
                    state.frame.left = rotate(state.frame.left);
                    state.frame.orthonormalize();
                }
            }
            const NodeId from = standing_node();
            check_node_limit(skeleton.size(), options.max_nodes);
            state.position += length * state.frame.heading;
            // Branch order counts the brackets opened since the parent node was drawn.
            const auto p = static_cast<std::size_t>(from);
            const std::uint32_t order =
                skeleton.branch_order[p] + (state.depth > node_depth[p] ? 1u : 0u);
            const double sign = length < 0 ? -1.0 : 1.0;
            state.current = skeleton.add_node(
                from, state.position, sign * state.frame.heading, sign * state.frame.left,
                state.frame.up, radius_of(state.width), order, state.colour, state.texture);
            node_depth.push_back(state.depth);
            break;
        }
        case Action::move: {
            double length = parameter_or(params, 1.0);
            if (!std::isfinite(length)) length = 0.0;
            state.position += length * state.frame.heading;
            start_piece();
            break;
        }
        case Action::turn_left:
            if (angle_ok) state.frame.turn(angle);
            break;
        case Action::turn_right:
            if (angle_ok) state.frame.turn(-angle);
            break;
        case Action::pitch_down:
            if (angle_ok) state.frame.pitch(angle);
            break;
        case Action::pitch_up:
            if (angle_ok) state.frame.pitch(-angle);
            break;
        case Action::roll_left:
            if (angle_ok) state.frame.roll(angle);
            break;
        case Action::roll_right:
            if (angle_ok) state.frame.roll(-angle);
            break;
        case Action::turn_around:
            state.frame.turn(180.0);
            break;
        case Action::level: {
            // L = (V x H) / |V x H| with V = +Z; undefined (and left alone) when H is vertical.
            const glm::dvec3 horizontal =
                glm::cross(glm::dvec3(0.0, 0.0, 1.0), state.frame.heading);
            const double length = glm::length(horizontal);
            if (length > 1e-9) {
                state.frame.left = horizontal / length;
                state.frame.up = glm::cross(state.frame.heading, state.frame.left);
            }
            break;
        }
        case Action::push:
            if (stack.size() >= options.limits.max_branch_depth)
                throw LimitError("branch nesting depth", options.limits.max_branch_depth,
                                 "raise the limit with --max-branch-depth (Python: "
                                 "max_branch_depth=)",
                                 "max_branch_depth");
            stack.push_back(state);
            ++state.depth;
            break;
        case Action::pop:
            if (!stack.empty()) {
                state = stack.back();
                stack.pop_back();
            }
            break;
        case Action::set_width_or_thinner:
        case Action::set_width_or_wider: {
            double width = state.width;
            if (!params.empty())
                width = params[0];
            else if (action == Action::set_width_or_thinner)
                width -= settings.width_increment;
            else
                width += settings.width_increment;
            if (std::isfinite(width)) state.width = std::max(width, 0.0);
            break;
        }
        case Action::tropism:
            if (!params.empty() && std::isfinite(params[0])) state.elasticity = params[0];
            break;
        case Action::sphere:
        case Action::disc: {
            // cpfg's diameter (the current width when absent), as a radius in length units.
            const double diameter = parameter_or(params, state.width);
            if (!std::isfinite(diameter)) {
                surface_warnings.warn(
                    "", i, i,
                    "has a non-finite diameter: no " +
                        std::string(action == Action::sphere ? "sphere" : "disc"));
                break;
            }
            add_instance(action == Action::sphere ? "sphere" : "disc",
                         glm::dvec3(std::abs(diameter) * 0.5 * width_scale), i);
            break;
        }
        case Action::instance: {
            // cpfg: the next module names the surface and carries its scale; it is consumed.
            if (!params.empty())
                surface_warnings.warn("", i, i,
                                      "has parameters, which cpfg's ~ does not take (they are "
                                      "ignored); put the scale on the surface: ~l(2)");
            const std::size_t id = i + 1;
            if (id >= drawn.size() || (drawn.symbol(id) < names_no_surface.size() &&
                                       names_no_surface[drawn.symbol(id)])) {
                surface_warnings.warn("", i, std::min(id, drawn.size() - 1),
                                      id >= drawn.size()
                                          ? "ends the word: '~' names no surface (write ~l)"
                                          : "names no surface: '~' must be followed by the "
                                            "surface's one-character name (write ~l)");
                break;
            }
            const auto scale_params = drawn.params(id);
            if (scale_params.size() > 3)
                surface_warnings.warn("", i, id,
                                      "has " + std::to_string(scale_params.size()) +
                                          " scale parameters; the first three are used "
                                          "(sx, sy, sz)");
            const glm::dvec3 scale = surface_scale(scale_params);
            i = id; // the id module is the surface's name, not a module of its own
            if (!finite(scale)) {
                surface_warnings.warn("", i - 1, i, "has a non-finite scale: no surface");
                break;
            }
            add_instance(std::string(symbols.name(drawn.symbol(id))), scale, i - 1);
            continue; // the consumed id records no polygon vertex
        }
        case Action::polygon_open:
            polygons.open(i, state.frame.heading, state.position, last_node());
            break;
        case Action::polygon_close:
            polygons.close(i, skeleton.polygons);
            break;
        case Action::polygon_vertex:
            break; // recorded below; outside a polygon cpfg's `.` is a spline point: ignored
        case Action::texture: {
            // @Tx(id): cpfg's texture for what follows; Ramus carries the id to the nodes (and
            // so the triangles) and instances drawn after it, for the artist's materials.
            if (params.empty() || !std::isfinite(params[0]) || params[0] < 0 ||
                params[0] > 4294967295.0) {
                drawing_warnings.warn("", i, i, "needs a texture id >= 0, @Tx(id): ignored");
                break;
            }
            state.texture = static_cast<std::uint32_t>(std::trunc(params[0]));
            break;
        }
        case Action::move_to: {
            // @M(x, y, z): the turtle jumps there without drawing (a new piece, like f).
            if (params.size() < 3) {
                drawing_warnings.warn("", i, i, "needs three coordinates, @M(x,y,z): ignored");
                break;
            }
            const glm::dvec3 to(params[0], params[1], params[2]);
            if (!finite(to)) break;
            state.position = to;
            start_piece();
            break;
        }
        case Action::set_heading: {
            // @R(hx,hy,hz) sets the heading, keeping up as near as it can; @R(hx,hy,hz,ux,uy,uz)
            // sets both (up made perpendicular to the heading).
            if (params.size() < 3) {
                drawing_warnings.warn("", i, i,
                                      "needs a heading, @R(hx,hy,hz) or @R(hx,hy,hz,ux,uy,uz): "
                                      "ignored");
                break;
            }
            const glm::dvec3 h(params[0], params[1], params[2]);
            const double h_length = glm::length(h);
            if (!finite(h) || h_length < 1e-12) break;
            const glm::dvec3 heading = h / h_length;
            glm::dvec3 up = state.frame.up;
            if (params.size() >= 6) {
                const glm::dvec3 u(params[3], params[4], params[5]);
                if (finite(u)) up = u;
            }
            up -= glm::dot(up, heading) * heading;
            if (glm::length(up) < 1e-9) { // up along the heading: keep the turtle's left instead
                glm::dvec3 left = state.frame.left - glm::dot(state.frame.left, heading) * heading;
                if (glm::length(left) < 1e-9) left = glm::cross(glm::dvec3(0, 1, 0), heading);
                if (glm::length(left) < 1e-9) left = glm::cross(glm::dvec3(1, 0, 0), heading);
                up = glm::cross(heading, glm::normalize(left));
            }
            up = glm::normalize(up);
            state.frame.heading = heading;
            state.frame.up = up;
            state.frame.left = glm::cross(up, heading);
            break;
        }
        case Action::not_drawn:
            drawing_warnings.warn("", i, i, "is a cpfg module that Ramus does not draw: ignored");
            break;
        case Action::cylinder_start:
            if (state.cylinder.open)
                cylinder_warnings.warn("", i, i,
                                       "starts a generalized cylinder inside another: the "
                                       "open one ends here without a last segment");
            state.cylinder.open = true;
            state.cylinder.position = state.position;
            state.cylinder.heading = state.frame.heading;
            state.cylinder.left = state.frame.left;
            state.cylinder.radius = radius_of(state.width);
            state.cylinder.node = standing_node();
            break;
        case Action::cylinder_point: {
            if (!state.cylinder.open) {
                cylinder_warnings.warn("", i, i,
                                       "has no @Gs before it (no generalized cylinder is open): "
                                       "ignored");
                break;
            }
            // The strips between the last control point and this one: cpfg's default 1.
            const double strips = parameter_or(params, 1.0);
            if (!std::isfinite(strips) || strips < 1.0)
                cylinder_warnings.warn("", i, i, "asks for fewer than one strip: one is drawn");
            const double whole = std::isfinite(strips) ? std::round(strips) : 1.0;
            if (whole > static_cast<double>(options.max_nodes))
                throw LimitError("nodes in the skeleton", options.max_nodes,
                                 "a generalized cylinder's @Gc/@Ge asks for " +
                                     format_number(whole) +
                                     " strips; raise the limit with --max-nodes (Python: "
                                     "max_nodes=)",
                                 "max_nodes");
            add_cylinder_segment(static_cast<std::uint64_t>(std::max(whole, 1.0)));
            if (symbol == cylinder_end) state.cylinder.open = false;
            break;
        }
        case Action::cylinder_tangents:
            // @Gt(a, b): the start and end tangent coefficients of the segments that follow
            // (@Gt(a): both a).
            if (!params.empty() && std::isfinite(params[0]))
                state.cylinder.start_tangent = state.cylinder.end_tangent = params[0];
            if (params.size() > 1 && std::isfinite(params[1]))
                state.cylinder.end_tangent = params[1];
            break;
        case Action::cylinder_radius:
            cylinder_warnings.warn("", i, i,
                                   "(a radius curve for a generalized cylinder) is not "
                                   "supported: ignored; the radius follows the turtle's width "
                                   "at each control point");
            break;
        case Action::colour_up:
        case Action::colour_down: {
            // cpfg: `;(n)` and `,(n)` set the index to n; `;` adds and `,` subtracts the colour
            // increment. A non-finite parameter is ignored.
            if (!params.empty()) {
                if (std::isfinite(params[0])) state.colour = wrap_colour(params[0]);
            } else {
                const double step = static_cast<double>(settings.colour_increment);
                state.colour = wrap_colour(static_cast<double>(state.colour) +
                                           (action == Action::colour_up ? step : -step));
            }
            break;
        }
        }
        // F and f record their end position (also when the move was empty), `.` the position.
        if (records_vertex[symbol] && polygons.recording())
            polygons.vertex(state.position, state.frame.up, state.colour);
    }
    polygons.finish();
    surface_warnings.finish();
    cylinder_warnings.finish();
    drawing_warnings.finish();
    compute_contour_normals(skeleton);
    return skeleton;
}

} // namespace
} // namespace ramus
