#include "lsystem/view_settings.hpp"

#include "lsystem/expression.hpp"

#include <algorithm>
#include <array>

namespace ramus::detail {

namespace {
thread_local const View* evaluating_view = nullptr;
}

double view_function_value(const View* view, double n, double x) {
    if (view == nullptr || !(n >= 1.0) || n > static_cast<double>(view->functions.size()))
        return 0.0;
    return view->functions[static_cast<std::size_t>(n) - 1].value(x);
}

double evaluating_view_function(double n, double x) {
    return view_function_value(evaluating_view, n, x);
}

double view_curve_value(const View* view, int axis, double n, double t) {
    if (view == nullptr || !(n >= 1.0) || n > static_cast<double>(view->curves.size())) return 0.0;
    return view->curves[static_cast<std::size_t>(n) - 1].at_length(t)[axis];
}

double evaluating_view_curve(int axis, double n, double t) {
    return view_curve_value(evaluating_view, axis, n, t);
}

ViewScope::ViewScope(const GrammarData& g) : saved_(evaluating_view) {
    evaluating_view = g.view.get();
}

ViewScope::~ViewScope() {
    evaluating_view = saved_;
}

std::vector<std::pair<std::size_t, std::string>>
apply_view_settings(const View& view, TurtleSettings& settings,
                    const std::vector<InlineViewCommand>& written) {
    std::vector<std::pair<std::size_t, std::string>> disagreements;
    const auto given_at = [&](const std::string& key) {
        for (const auto& [k, where] : view.given_at)
            if (k == key) return where;
        return view.file;
    };
    // `keys`: the grammar commands that set this field; `view_key`: the view's key for it.
    const auto take = [&](auto& field, const auto& value, std::initializer_list<const char*> keys,
                          const std::string& view_key, const std::string& shown_view,
                          const std::string& shown_grammar) {
        if (field != value)
            for (const InlineViewCommand& c : written)
                if (std::find_if(keys.begin(), keys.end(),
                                 [&](const char* k) { return c.key == k; }) != keys.end())
                    disagreements.emplace_back(
                        c.line, "'" + c.key + ":' here gives " + shown_grammar +
                                    "; the view file (" + given_at(view_key) + ") gives " +
                                    shown_view +
                                    ", which is used (the view file wins, as in cpfg)");
        field = value;
    };
    const auto number = [](double v) { return format_number(v); };
    if (view.angle_increment)
        take(settings.angle_increment, *view.angle_increment, {"angle increment", "angle factor"},
             "angle increment", "angle increment " + number(*view.angle_increment),
             "angle increment " + number(settings.angle_increment));
    if (view.initial_width)
        take(settings.initial_width, *view.initial_width, {"initial line width"},
             "initial line width", number(*view.initial_width), number(settings.initial_width));
    if (view.width_increment)
        take(settings.width_increment, *view.width_increment, {"line width increment"},
             "line width increment", number(*view.width_increment),
             number(settings.width_increment));
    if (view.initial_colour)
        take(settings.initial_colour, *view.initial_colour, {"initial color"}, "initial color",
             std::to_string(*view.initial_colour), std::to_string(settings.initial_colour));
    if (view.colour_increment)
        take(settings.colour_increment, *view.colour_increment, {"color increment"},
             "color increment", std::to_string(*view.colour_increment),
             std::to_string(settings.colour_increment));
    if (view.tropism) {
        // Compared as one value: the three components of the direction.
        const auto shown = [&](const double* d) {
            return "T: " + number(d[0]) + " " + number(d[1]) + " " + number(d[2]);
        };
        std::array<double, 3> current{settings.tropism[0], settings.tropism[1],
                                      settings.tropism[2]};
        const std::string grammar_side = shown(settings.tropism);
        take(current, *view.tropism, {"tropism"}, "tropism direction", shown(view.tropism->data()),
             grammar_side);
        std::copy(current.begin(), current.end(), settings.tropism);
    }
    if (view.elasticity)
        take(settings.tropism_elasticity, *view.elasticity, {"tropism"}, "initial elasticity",
             "E: " + number(*view.elasticity), "E: " + number(settings.tropism_elasticity));
    return disagreements;
}

} // namespace ramus::detail
