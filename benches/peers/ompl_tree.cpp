// Algorithm 1's tree problem grown by OMPL's kinodynamic RRT (ompl::control::RRT), timed.
//
// State: x, y, z (RealVector(3)), heading (SO2), depth in slots (RealVector(1)); the metric is
// 3-D Euclidean distance between positions, as Umbra's nearest-vertex rule uses. Controls: the
// 9 (turn, climb) choices of (13) as a DiscreteControlSpace 0..8. One propagation step of τ per
// control (min = max control duration 1). Samples are drawn uniformly in the same cylinder as
// Umbra's Cylinder::around; a state is valid inside the cylinder and the altitude band, at most
// L slots deep. No goal is ever satisfied; the planner stops when its tree holds the asked
// number of vertices (root included).
//
// Usage: ompl_tree vertices=5000 reps=11 control_samples=1 seed=1 <problem keys of
//        `umbra bench --tree`> ; prints `result peer=... vertices=... median_ms=...`.

#include <ompl/config.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/goals/GoalRegion.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SO2StateSpace.h>
#include <ompl/control/SimpleDirectedControlSampler.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/control/planners/rrt/RRT.h>
#include <ompl/control/spaces/DiscreteControlSpace.h>
#include <ompl/datastructures/NearestNeighborsGNATNoThreadSafety.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace oc = ompl::control;

struct Problem {
    double x0, y0, z0, heading0;     // root
    double step_m, climb_m, turn_rad; // V·τ, W·τ, U·τ
    double tau_s;                     // τ
    int depth;                        // L
    double zmin, zmax;                // altitude band
    double cx, cy, radius, zlo, zhi;  // sampling cylinder
};

// Positions (x, y, z), heading, depth; distance is between positions only.
class UavSpace : public ob::CompoundStateSpace {
public:
    UavSpace() {
        setName("UavSpace");
        addSubspace(std::make_shared<ob::RealVectorStateSpace>(3), 1.0);
        addSubspace(std::make_shared<ob::SO2StateSpace>(), 0.0);
        addSubspace(std::make_shared<ob::RealVectorStateSpace>(1), 0.0);
        lock();
    }
    static double *pos(ob::State *s) {
        return s->as<StateType>()->as<ob::RealVectorStateSpace::StateType>(0)->values;
    }
    static const double *pos(const ob::State *s) {
        return s->as<StateType>()->as<ob::RealVectorStateSpace::StateType>(0)->values;
    }
    static double &heading(ob::State *s) { return s->as<StateType>()->as<ob::SO2StateSpace::StateType>(1)->value; }
    static double heading(const ob::State *s) {
        return s->as<StateType>()->as<ob::SO2StateSpace::StateType>(1)->value;
    }
    static double &depth(ob::State *s) {
        return s->as<StateType>()->as<ob::RealVectorStateSpace::StateType>(2)->values[0];
    }
    static double depth(const ob::State *s) {
        return s->as<StateType>()->as<ob::RealVectorStateSpace::StateType>(2)->values[0];
    }
    double distance(const ob::State *a, const ob::State *b) const override {
        const double *p = pos(a), *q = pos(b);
        const double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
        return std::sqrt(dx * dx + dy * dy + dz * dz);
    }
};

// Uniform in the cylinder: (x, y) by rejection from the enclosing square, then z, as Umbra's
// Cylinder::sample draws. Heading and depth do not enter the metric; they are set to 0.
class CylinderSampler : public ob::StateSampler {
public:
    CylinderSampler(const ob::StateSpace *space, const Problem &p) : ob::StateSampler(space), p_(p) {}
    void sampleUniform(ob::State *s) override {
        double u, v;
        do {
            u = rng_.uniformReal(-1.0, 1.0);
            v = rng_.uniformReal(-1.0, 1.0);
        } while (u * u + v * v > 1.0);
        double *x = UavSpace::pos(s);
        x[0] = p_.cx + p_.radius * u;
        x[1] = p_.cy + p_.radius * v;
        x[2] = rng_.uniformReal(p_.zlo, p_.zhi);
        UavSpace::heading(s) = 0.0;
        UavSpace::depth(s) = 0.0;
    }
    void sampleUniformNear(ob::State *s, const ob::State *, double) override { sampleUniform(s); }
    void sampleGaussian(ob::State *s, const ob::State *, double) override { sampleUniform(s); }

private:
    Problem p_;
};

// (θ wrapped into (−π, π], as Umbra's wrap_angle).
static double wrap(double a) {
    if (a > -M_PI && a <= M_PI) return a;
    double w = a - 2.0 * M_PI * std::floor((a + M_PI) / (2.0 * M_PI));
    if (w <= -M_PI) return w + 2.0 * M_PI;
    if (w > M_PI) return w - 2.0 * M_PI;
    return w;
}

// (13), as crates/umbra/src/model/dynamics.rs: per slot, move V·τ along the heading before the
// turn, climb w·τ, then turn u·τ. Control k in 0..8 is turn k / 3 and climb k % 3 (−, 0, +),
// Umbra's Control::ALL order.
class Dynamics : public oc::StatePropagator {
public:
    Dynamics(const oc::SpaceInformationPtr &si, const Problem &p) : oc::StatePropagator(si), p_(p) {}
    void propagate(const ob::State *from, const oc::Control *c, double, ob::State *to) const override {
        ++calls;
        const int k = c->as<oc::DiscreteControlSpace::ControlType>()->value;
        const double u = double(k / 3 - 1), w = double(k % 3 - 1);
        const double *p = UavSpace::pos(from);
        const double th = UavSpace::heading(from);
        double *q = UavSpace::pos(to);
        q[0] = p[0] + p_.step_m * std::cos(th);
        q[1] = p[1] + p_.step_m * std::sin(th);
        q[2] = p[2] + w * p_.climb_m;
        UavSpace::heading(to) = wrap(th + u * p_.turn_rad);
        UavSpace::depth(to) = UavSpace::depth(from) + 1.0;
    }
    mutable unsigned long calls = 0;

private:
    Problem p_;
};

// Inside the cylinder (with 1e-9 m of slack for rounding on its rim) and the band, at most L deep.
class Validity : public ob::StateValidityChecker {
public:
    Validity(const ob::SpaceInformationPtr &si, const Problem &p) : ob::StateValidityChecker(si), p_(p) {}
    bool isValid(const ob::State *s) const override {
        const double *x = UavSpace::pos(s);
        const double dx = x[0] - p_.cx, dy = x[1] - p_.cy;
        return dx * dx + dy * dy <= (p_.radius + 1e-9) * (p_.radius + 1e-9) && x[2] >= p_.zlo && x[2] <= p_.zhi &&
               x[2] >= p_.zmin && x[2] <= p_.zmax && UavSpace::depth(s) <= p_.depth;
    }

private:
    Problem p_;
};

// Never satisfied, so RRT grows until its termination condition.
class NoGoal : public ob::Goal {
public:
    explicit NoGoal(const ob::SpaceInformationPtr &si) : ob::Goal(si) {}
    bool isSatisfied(const ob::State *) const override { return false; }
};

// control::RRT with its vertex count (the size of its nearest-neighbour structure) exposed.
class CountingRRT : public oc::RRT {
public:
    using oc::RRT::RRT;
    std::size_t vertices() const { return nn_ ? nn_->size() : 0; }
    std::string nn_kind() const {
        if (dynamic_cast<ompl::NearestNeighborsGNATNoThreadSafety<Motion *> *>(nn_.get()) != nullptr)
            return "GNATNoThreadSafety";
        return "other";
    }
};

static std::map<std::string, std::string> parse(int argc, char **argv) {
    std::map<std::string, std::string> kv;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        auto eq = a.find('=');
        if (eq == std::string::npos) throw std::runtime_error("expected key=value, got `" + a + "`");
        kv[a.substr(0, eq)] = a.substr(eq + 1);
    }
    return kv;
}

static double num(const std::map<std::string, std::string> &kv, const std::string &k) {
    auto it = kv.find(k);
    if (it == kv.end()) throw std::runtime_error("missing " + k + "=");
    return std::stod(it->second);
}

int main(int argc, char **argv) try {
    const auto kv = parse(argc, argv);
    const Problem p{num(kv, "x0"),    num(kv, "y0"),     num(kv, "z0"),       num(kv, "heading0"), num(kv, "step_m"),
                    num(kv, "climb_m"), num(kv, "turn_rad"), num(kv, "tau_s"), int(num(kv, "depth")), num(kv, "zmin"),
                    num(kv, "zmax"),  num(kv, "cx"),     num(kv, "cy"),       num(kv, "radius"),   num(kv, "zlo"),
                    num(kv, "zhi")};
    const std::size_t vertices = std::size_t(num(kv, "vertices"));
    const int reps = int(num(kv, "reps"));
    const int k = kv.count("control_samples") ? int(num(kv, "control_samples")) : 1;
    ompl::RNG::setSeed(kv.count("seed") ? (std::uint_fast32_t)num(kv, "seed") : 1);
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);

    auto space = std::make_shared<UavSpace>();
    ob::RealVectorBounds pos(3);
    pos.setLow(0, p.cx - p.radius), pos.setHigh(0, p.cx + p.radius);
    pos.setLow(1, p.cy - p.radius), pos.setHigh(1, p.cy + p.radius);
    pos.setLow(2, p.zlo), pos.setHigh(2, p.zhi);
    space->as<ob::RealVectorStateSpace>(0)->setBounds(pos);
    space->as<ob::RealVectorStateSpace>(2)->setBounds(0.0, double(p.depth));
    space->setStateSamplerAllocator([p](const ob::StateSpace *s) { return std::make_shared<CylinderSampler>(s, p); });
    auto controls = std::make_shared<oc::DiscreteControlSpace>(space, 0, 8);

    std::vector<double> ms;
    std::size_t grown = 0;
    unsigned long iterations = 0;
    std::string nn;
    int max_depth = 0;
    for (int r = 0; r < reps; ++r) {
        auto si = std::make_shared<oc::SpaceInformation>(space, controls);
        auto dyn = std::make_shared<Dynamics>(si, p);
        si->setStatePropagator(dyn);
        si->setStateValidityChecker(std::make_shared<Validity>(si, p));
        si->setPropagationStepSize(p.tau_s);
        si->setMinMaxControlDuration(1, 1);
        if (k > 1)
            si->setDirectedControlSamplerAllocator([k](const oc::SpaceInformation *s) {
                return std::make_shared<oc::SimpleDirectedControlSampler>(s, k);
            });
        si->setup();
        ob::ScopedState<> start(space);
        UavSpace::pos(start.get())[0] = p.x0;
        UavSpace::pos(start.get())[1] = p.y0;
        UavSpace::pos(start.get())[2] = p.z0;
        UavSpace::heading(start.get()) = p.heading0;
        UavSpace::depth(start.get()) = 0.0;
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        pdef->addStartState(start);
        pdef->setGoal(std::make_shared<NoGoal>(si));
        auto planner = std::make_shared<CountingRRT>(si);
        planner->setProblemDefinition(pdef);
        planner->setup();
        const ob::PlannerTerminationCondition ptc([&] { return planner->vertices() >= vertices; });
        const auto t0 = std::chrono::steady_clock::now();
        planner->solve(ptc);
        const auto t1 = std::chrono::steady_clock::now();
        ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        grown = planner->vertices();
        iterations += dyn->calls;
        nn = planner->nn_kind();
        if (r + 1 == reps) {
            // Outside the timing: every vertex is valid (inside the region, at most L deep).
            ob::PlannerData pd(si);
            planner->getPlannerData(pd);
            Validity valid(si, p);
            for (unsigned int v = 0; v < pd.numVertices(); ++v) {
                const ob::State *s = pd.getVertex(v).getState();
                max_depth = std::max(max_depth, int(UavSpace::depth(s)));
                if (!valid.isValid(s)) throw std::runtime_error("a vertex outside the region");
            }
        }
    }
    std::sort(ms.begin(), ms.end());
    const double median = ms[(ms.size() - 1) / 2];
    std::printf("result peer=ompl-rrt-k%d vertices=%zu iterations_per_rep=%.0f max_depth=%d reps=%d median_ms=%.4f vertices_per_s=%.0f nn=%s ompl=%d.%d.%d\n",
                k, grown, double(iterations) / (double(reps) * k), max_depth, reps, median, double(grown) / (median / 1e3), nn.c_str(),
                OMPL_MAJOR_VERSION, OMPL_MINOR_VERSION, OMPL_PATCH_VERSION);
    return 0;
} catch (const std::exception &e) {
    std::fprintf(stderr, "ompl_tree: %s\n", e.what());
    return 2;
}
