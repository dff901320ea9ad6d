// join_sides (cpp/src/tess/joined_sides.cpp): a side shared as a degree-raised copy takes the
// lower degree's curve, in its own direction; one whose end point moved within the tolerance
// too, with the corner moved onto the curve's; sides further apart than the tolerance and
// rational sides whose weights vary are left alone.
#include <cmath>
#include <stdexcept>
#include <vector>

#include "bezcore/joined_sides.hpp"
#include "check.hpp"

using namespace bezcore;

// A bicubic on y >= 0 whose side v = 0 (its row b = 0) is `side` (4 points), and a patch of degree
// (degree, 3) on y <= 0 whose side v = 0 is `high` (degree + 1 points); both polynomial.
static std::vector<double> net(const std::vector<double>& side, int degree, double down) {
    std::vector<double> out;
    for (int a = 0; a <= degree; ++a)
        for (int b = 0; b <= 3; ++b) {
            out.push_back(side[a * 3]);
            out.push_back(side[a * 3 + 1] + down * b);
            out.push_back(side[a * 3 + 2] + 0.1 * b * b);
        }
    return out;
}

static TessBatch batch(const std::vector<double>& ctrl, int degu, int degv, int dim = 3) {
    TessBatch b;
    b.ctrl = ctrl.data();
    b.patches = 1;
    b.degu = degu;
    b.degv = degv;
    b.dim = dim;
    return b;
}

int main() {
    const std::vector<double> cubic = {0, 0, 0.1, 0.3, 0, 0.4, 0.7, 0, -0.2, 1, 0, 0};
    // the cubic raised to degree 4 exactly where the arithmetic is: (i/4) p_{i-1} + (1 - i/4) p_i
    std::vector<double> quartic(15);
    for (int c = 0; c < 3; ++c) {
        quartic[c] = cubic[c];
        quartic[12 + c] = cubic[9 + c];
        for (int i = 1; i <= 3; ++i) quartic[i * 3 + c] = (i / 4.0) * cubic[(i - 1) * 3 + c] + (1 - i / 4.0) * cubic[i * 3 + c];
    }
    quartic[5] += 3e-9;  // rounded apart, as data written with few digits is
    const std::vector<double> low = net(cubic, 3, 0.3), high = net(quartic, 4, -0.3);

    JoinReport report;
    std::vector<JoinedSides> j = join_sides({batch(low, 3, 3), batch(high, 4, 3)}, 1e-8, report);
    CHECK(j.size() == 2 && j[0].curve.empty() && j[0].degree.empty());
    CHECK(j[1].degree.size() == 1 && j[1].max_degree == 3 && report.joins.size() == 1);
    CHECK(j[1].curve.size() == 4 && j[1].curve[0] == 0 && j[1].curve[1] == -1 && j[1].curve[2] == -1 &&
          j[1].curve[3] == -1 && j[1].degree[0] == 3);
    for (int i = 0; i < 12; ++i) CHECK(j[1].points[i] == cubic[i]);  // side 0, in its own direction
    // the tolerance is a share of the curve's size: the cubic's box has the diagonal hypot(1, 0.6)
    CHECK(std::fabs(report.gap - 3e-9) < 1e-15 && std::fabs(report.gap_ratio - report.gap / std::hypot(1.0, 0.6)) < 1e-18);
    CHECK(report.joins[0].batch == 1 && report.joins[0].side == 0 && report.joins[0].curve_batch == 0 &&
          report.joins[0].curve_side == 0 && !report.joins[0].opposite);

    // the raised patch held the other way along the side: the curve comes reversed
    std::vector<double> flipped;
    for (int a = 4; a >= 0; --a) flipped.insert(flipped.end(), high.begin() + a * 12, high.begin() + (a + 1) * 12);
    j = join_sides({batch(low, 3, 3), batch(flipped, 4, 3)}, 1e-8, report);
    CHECK(j[1].degree.size() == 1 && report.joins.size() == 1 && report.joins[0].opposite);
    for (int i = 0; i < 4; ++i)
        for (int c = 0; c < 3; ++c) CHECK(j[1].points[i * 3 + c] == cubic[(3 - i) * 3 + c]);

    // beyond the tolerance (3e-9 is 2.6e-9 of the size), each keeps its own
    j = join_sides({batch(low, 3, 3), batch(high, 4, 3)}, 2e-9, report);
    CHECK(j[1].degree.empty() && report.joins.empty() && report.corner_moves.empty());

    // an end point moved within the tolerance: joined, and the corner moves onto the curve's
    // end point, in either direction along the side; beyond it, or with tolerance 0, not
    std::vector<double> moved = high;
    moved[0] += 1e-12;
    for (int flip = 0; flip < 2; ++flip) {
        std::vector<double> m = moved;
        if (flip) {
            m.clear();
            for (int a = 4; a >= 0; --a) m.insert(m.end(), moved.begin() + a * 12, moved.begin() + (a + 1) * 12);
        }
        j = join_sides({batch(low, 3, 3), batch(m, 4, 3)}, 1e-3, report);
        CHECK(j[1].degree.size() == 1 && report.joins.size() == 1 && report.joins[0].opposite == (flip == 1));
        CHECK(report.corner_moves == std::vector<double>({1e-12, 0, 0.1, 0, 0, 0.1}));
        CHECK(std::fabs(report.gap - 3e-9) < 1e-15);  // the widest: the inner point's
        for (int i = 0; i < 4; ++i)
            for (int c = 0; c < 3; ++c) CHECK(j[1].points[i * 3 + c] == cubic[(flip ? 3 - i : i) * 3 + c]);
    }
    for (double far : {1e-2, 0.0}) {
        std::vector<double> m = high;
        m[0] += far == 0 ? 1e-12 : far;
        j = join_sides({batch(low, 3, 3), batch(m, 4, 3)}, far == 0 ? 0.0 : 1e-3, report);
        CHECK(j[1].degree.empty() && report.joins.empty() && report.corner_moves.empty());
    }
    // moved_corner finds each `from` among several, and nothing else
    const std::vector<double> moves = {-1, 5, 5, 9, 9, 9, 0, -0.0, 2, 7, 7, 7, 0, 1, -3, 8, 8, 8};
    const double at_zero[3] = {0, 0, 2}, between[3] = {0, 0.5, 0}, nan[3] = {0, NAN, -3};
    CHECK(moved_corner(moves.data(), 3, moves.data()) == moves.data() + 3);
    CHECK(moved_corner(moves.data(), 3, at_zero) == moves.data() + 9);  // -0 and +0 alike
    CHECK(moved_corner(moves.data(), 3, moves.data() + 12) == moves.data() + 15);
    CHECK(!moved_corner(moves.data(), 3, between) && !moved_corner(moves.data(), 3, nan) &&
          !moved_corner(moves.data(), 0, moves.data()));

    // a rational copy: weight 2 along the side joins (its Euclidean points are the curve), a
    // weight that varies along it does not
    for (int vary = 0; vary < 2; ++vary) {
        std::vector<double> h;
        for (std::size_t i = 0; i < high.size(); i += 3) {
            const long a = static_cast<long>(i / 12), b = static_cast<long>(i / 3 % 4);
            const double w = b == 0 ? (vary && a == 2 ? 3.0 : 2.0) : 1.5;
            for (int c = 0; c < 3; ++c) h.push_back(high[i + c] * w);
            h.push_back(w);
        }
        j = join_sides({batch(low, 3, 3), batch(h, 4, 3, 4)}, 1e-8, report);
        CHECK(vary ? j[1].degree.empty() : j[1].degree.size() == 1);
    }
    bool threw = false;
    try {
        join_sides({batch(low, 3, 3)}, -1, report);
    } catch (const std::invalid_argument&) {
        threw = true;
    }
    CHECK(threw);
    return bztest::finish("test_joined_sides");
}
