// lsq_ceres.cpp — the Ceres Solver bridge behind fit/lsq.h, the only C++17 in gonio.
// One CostFunction with one parameter block forwards Evaluate to the C callback (the model,
// the projection and the finite differences all stay in C); bounds go to
// Problem::SetParameter{Lower,Upper}Bound and the minimiser is a trust region (LM or
// subspace dogleg), the only Ceres minimiser that honours bounds. Logging is silent: no
// glog initialisation, no globals.
#include "lsq.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace {

// Forwards r(x) and J(x) to the C callback.
class CallbackCost final : public ceres::CostFunction {
  public:
    explicit CallbackCost(const gn_lsq_problem *p) : p_(p)
    {
        set_num_residuals(static_cast<int>(p->nres));
        mutable_parameter_block_sizes()->push_back(p->npar);
    }

    bool Evaluate(double const *const *parameters, double *residuals,
                  double **jacobians) const override
    {
        double *jac = jacobians ? jacobians[0] : nullptr;
        return p_->eval(p_->user, parameters[0], residuals, jac) == 0;
    }

  private:
    const gn_lsq_problem *p_;
};

} // namespace

extern "C" int gn_lsq_solve(const gn_lsq_problem *p, const gn_lsq_opts *o, double *x,
                            gn_lsq_summary *s)
{
    std::memset(s, 0, sizeof *s);
    if (!p || p->npar <= 0 || p->nres <= 0 || !p->eval || !x) {
        std::snprintf(s->message, sizeof s->message, "lsq: bad problem");
        return -1;
    }
    for (int k = 0; k < p->npar; k++) {
        if (p->lo)
            x[k] = std::max(x[k], p->lo[k]);
        if (p->hi)
            x[k] = std::min(x[k], p->hi[k]);
    }
    try {
        ceres::Problem::Options po;
        po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
        ceres::Problem problem(po);
        problem.AddResidualBlock(new CallbackCost(p), nullptr, x);
        for (int k = 0; k < p->npar; k++) {
            if (p->lo && std::isfinite(p->lo[k]))
                problem.SetParameterLowerBound(x, k, p->lo[k]);
            if (p->hi && std::isfinite(p->hi[k]))
                problem.SetParameterUpperBound(x, k, p->hi[k]);
        }
        ceres::Solver::Options so;
        so.minimizer_type = ceres::TRUST_REGION;
        so.trust_region_strategy_type =
            o && o->dogleg ? ceres::DOGLEG : ceres::LEVENBERG_MARQUARDT;
        if (o && o->dogleg)
            so.dogleg_type = ceres::SUBSPACE_DOGLEG;
        // Tall problems (≥ 1e5 residuals, ≤ 10 parameters): the normal equations are
        // far cheaper than a QR of the whole Jacobian and, Jacobi-scaled, accurate enough.
        so.linear_solver_type =
            p->nres >= 100000 ? ceres::DENSE_NORMAL_CHOLESKY : ceres::DENSE_QR;
        so.max_num_iterations = o && o->max_iter > 0 ? o->max_iter : 100;
        if (o && o->ftol > 0)
            so.function_tolerance = o->ftol;
        if (o && o->gtol > 0)
            so.gradient_tolerance = o->gtol;
        if (o && o->xtol > 0)
            so.parameter_tolerance = o->xtol;
        so.num_threads = 1;
        so.logging_type = ceres::SILENT;
        so.minimizer_progress_to_stdout = false;
        ceres::Solver::Summary sum;
        ceres::Solve(so, &problem, &sum);
        s->initial_cost = sum.initial_cost;
        s->final_cost = sum.final_cost;
        s->iterations = sum.num_successful_steps + sum.num_unsuccessful_steps;
        s->converged = sum.termination_type == ceres::CONVERGENCE;
        s->usable = sum.IsSolutionUsable();
        s->seconds = sum.total_time_in_seconds;
        std::snprintf(s->message, sizeof s->message, "%s", sum.message.c_str());
        return s->usable ? 0 : -1;
    } catch (const std::exception &ex) {
        std::snprintf(s->message, sizeof s->message, "lsq: %s", ex.what());
        return -1;
    }
}
