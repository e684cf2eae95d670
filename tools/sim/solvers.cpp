#include "solvers.hpp"

#include "excov/config.hpp"
#include "tool_errors.hpp"

#include <stdexcept>

#if EXCOV_HAVE_CBC
#include "excov/planner/cbc_orienteering.hpp"
#endif

namespace excov::sim {

#if EXCOV_HAVE_CBC
bool have_cbc() { return true; }
OrienteeringSolver cbc_solver(double time_limit_s) {
  return [time_limit_s](const OrienteeringProblem& p, const OrienteeringRoute& warm) {
    CbcOptions o;
    o.time_limit_s = time_limit_s;
    o.warm_start = &warm;
    auto r = solve_orienteering_cbc(p, o);
    return r ? r.value().route : OrienteeringRoute{};
  };
}
#else
bool have_cbc() { return false; }
OrienteeringSolver cbc_solver(double) {
  throw tools::UsageError("--solver cbc: this excov-sim was built without CBC (install coinor-libcbc-dev and rebuild)");
}
#endif

}  // namespace excov::sim
