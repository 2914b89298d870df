#include "softgrasp/qp/kkt_check.hpp"

#include <algorithm>
#include <cmath>

namespace softgrasp::qp {
namespace {

// Sign and complementarity of one constraint row l <= value <= u with multiplier y.
void check_row(double value, double lo, double hi, double y, double scale, KktReport& r) {
  r.primal_feasibility = std::max({r.primal_feasibility, (lo - value) / scale, (value - hi) / scale});
  if (y > 0.0) {
    if (!std::isfinite(hi))
      r.dual_feasibility = std::max(r.dual_feasibility, y / scale);
    else
      r.complementarity = std::max(r.complementarity, y * std::abs(hi - value) / scale);
  } else if (y < 0.0) {
    if (!std::isfinite(lo))
      r.dual_feasibility = std::max(r.dual_feasibility, -y / scale);
    else
      r.complementarity = std::max(r.complementarity, -y * std::abs(value - lo) / scale);
  }
}

double inf_norm(const Eigen::VectorXd& v) { return v.size() > 0 ? v.lpNorm<Eigen::Infinity>() : 0.0; }

}  // namespace

double KktReport::worst() const {
  return std::max({stationarity, primal_feasibility, dual_feasibility, complementarity});
}

KktReport check_kkt(const QpProblem& p, const Eigen::VectorXd& x, const Eigen::VectorXd& y_box,
                    const Eigen::VectorXd& y_ineq, const Eigen::VectorXd& y_eq) {
  KktReport r;
  const Eigen::VectorXd qx = p.q * x;
  const Eigen::VectorXd cty = y_box + p.a_ineq.transpose() * y_ineq + p.a_eq.transpose() * y_eq;
  const double dscale = 1.0 + std::max({inf_norm(qx), inf_norm(p.c), inf_norm(cty)});
  r.stationarity = inf_norm(Eigen::VectorXd(qx + p.c + cty)) / dscale;
  const Eigen::VectorXd ax = p.a_ineq * x, aex = p.a_eq * x;
  const double pscale = 1.0 + std::max({inf_norm(x), inf_norm(ax), inf_norm(aex)});
  const double yscale = 1.0 + std::max({inf_norm(y_box), inf_norm(y_ineq), inf_norm(y_eq)});
  const double cscale = pscale * yscale;
  KktReport feas;
  for (Eigen::Index i = 0; i < x.size(); ++i) check_row(x(i), p.lower(i), p.upper(i), y_box(i), pscale, feas);
  for (Eigen::Index j = 0; j < ax.size(); ++j)
    check_row(ax(j), p.lower_ineq(j), p.upper_ineq(j), y_ineq(j), pscale, feas);
  for (Eigen::Index j = 0; j < aex.size(); ++j)
    feas.primal_feasibility = std::max(feas.primal_feasibility, std::abs(aex(j) - p.b_eq(j)) / pscale);
  r.primal_feasibility = feas.primal_feasibility;
  // Dual feasibility relative to the multiplier scale; complementarity to both.
  r.dual_feasibility = feas.dual_feasibility * pscale / yscale;
  r.complementarity = feas.complementarity * pscale / cscale;
  return r;
}

InfeasibilityReport check_primal_infeasibility(const QpProblem& p, const Eigen::VectorXd& y_box,
                                               const Eigen::VectorXd& y_ineq, const Eigen::VectorXd& y_eq) {
  InfeasibilityReport r;
  const double yn = std::max({inf_norm(y_box), inf_norm(y_ineq), inf_norm(y_eq)});
  if (!(yn > 0.0)) {
    r.ct_y = 0.0;
    r.support = 0.0;
    return r;
  }
  const Eigen::VectorXd cty = y_box + p.a_ineq.transpose() * y_ineq + p.a_eq.transpose() * y_eq;
  // Relative to the size of the terms summed.
  double term = 0.0;
  for (Eigen::Index j = 0; j < y_ineq.size(); ++j)
    term = std::max(term, std::abs(y_ineq(j)) * p.a_ineq.row(j).norm());
  for (Eigen::Index j = 0; j < y_eq.size(); ++j)
    term = std::max(term, std::abs(y_eq(j)) * p.a_eq.row(j).norm());
  term = std::max(term, inf_norm(y_box));
  r.ct_y = inf_norm(cty) / term;
  double support = 0.0;
  // Weight on an infinite side makes the support function +inf; rounding-size
  // weight (below 1e-12 ||y||) is ignored.
  auto side = [&](double y, double lo, double hi) {
    if (y > 0.0) {
      if (std::isfinite(hi))
        support += y * hi;
      else if (y > 1e-12 * yn)
        r.uses_infinite_bound = true;
    } else if (y < 0.0) {
      if (std::isfinite(lo))
        support += y * lo;
      else if (-y > 1e-12 * yn)
        r.uses_infinite_bound = true;
    }
  };
  for (Eigen::Index i = 0; i < y_box.size(); ++i) side(y_box(i), p.lower(i), p.upper(i));
  for (Eigen::Index j = 0; j < y_ineq.size(); ++j) side(y_ineq(j), p.lower_ineq(j), p.upper_ineq(j));
  for (Eigen::Index j = 0; j < y_eq.size(); ++j) support += y_eq(j) * p.b_eq(j);
  r.support = support / yn;
  return r;
}

UnboundednessReport check_dual_infeasibility(const QpProblem& p, const Eigen::VectorXd& d) {
  UnboundednessReport r;
  const double dn = inf_norm(d);
  if (!(dn > 0.0)) {
    r.qd = r.cone = 1.0;
    return r;
  }
  const double qmax = p.q.size() > 0 ? std::max(p.q.cwiseAbs().maxCoeff(), 1e-300) : 1e-300;
  r.qd = inf_norm(Eigen::VectorXd(p.q * d)) / (qmax * dn);
  r.cd = p.c.dot(d) / (std::max(inf_norm(p.c), 1e-300) * dn);
  double cone = 0.0;
  auto row = [&](double ad, double lo, double hi, double norm) {
    norm = std::max(norm, 1e-300);
    if (std::isfinite(hi)) cone = std::max(cone, ad / (norm * dn));
    if (std::isfinite(lo)) cone = std::max(cone, -ad / (norm * dn));
  };
  for (Eigen::Index i = 0; i < d.size(); ++i) row(d(i), p.lower(i), p.upper(i), 1.0);
  const Eigen::VectorXd ad = p.a_ineq * d, aed = p.a_eq * d;
  for (Eigen::Index j = 0; j < ad.size(); ++j)
    row(ad(j), p.lower_ineq(j), p.upper_ineq(j), p.a_ineq.row(j).norm());
  for (Eigen::Index j = 0; j < aed.size(); ++j)
    cone = std::max(cone, std::abs(aed(j)) / (std::max(p.a_eq.row(j).norm(), 1e-300) * dn));
  r.cone = cone;
  return r;
}

}  // namespace softgrasp::qp
