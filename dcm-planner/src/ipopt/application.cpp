// Ipopt 3.11's C interface, with two differences: the registry of Ipopt's options is shared by
// the problems of a thread instead of made for each (the Rust layer drops it at the end of a
// solve unless the caller solves again and again: a pattern memory is installed), and the native LDLᵀ is installed in each problem that
// asks for it (NativeSolver below, Ipopt's `linear_solver custom`), not in the process.
//
// Why this file exists: the stock CreateIpoptProblem builds a fresh IpoptApplication, whose
// constructor registers all of Ipopt's ~350 options into a new registry (measured 0.11 ms, and
// about half that again to free it), a tenth of a warm replan. Ipopt's C++ API lets an
// application share a registry, which its C API does not expose. Everything else behaves as
// the C interface does: the same callbacks (IpStdCInterface.h's types), the same options file
// and journals, the same status codes; but the callbacks get Ipopt's own x and λ, not copies,
// so they must not write to them (the Rust layer's do not). The registry is per thread because Ipopt's SmartPtr
// counts references without atomics; nothing else is shared, so solves on different threads
// stay independent.
//
// Why per problem: Ipopt's MA27 slot (HSLLoader's LSL_setMA27) is one for the whole process, so
// a solver put there would also answer every other Ipopt user in the process that asks for
// MA27, and an HSL library loaded by one of them would replace it in ours. Ipopt 3.11's
// AlgorithmBuilder takes an application's own linear solver for one problem instead; the
// classes it needs are declared in ipopt311_linear_solver.hpp (Debian does not ship them).
//
// No C++ exception leaves this file: every entry point catches them all.

#include "IpIpoptApplication.hpp"
#include "IpTNLP.hpp"
#include "IpTNLPAdapter.hpp"
#include "IpStdCInterface.h"
#include "HSLLoader.h"
#include "ipopt311_linear_solver.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

// The native solver's entry points, with MA27's calling convention (HSLLoader.h's types).
struct DcmMa27 {
  ma27id_t ma27id;
  ma27ad_t ma27ad;
  ma27bd_t ma27bd;
  ma27cd_t ma27cd;
};

// One problem: its sizes, bounds and callbacks, and the application that solves it.
struct DcmIpoptProblem {
  ::Index n;
  ::Index m;
  std::vector<::Number> x_lower, x_upper, g_lower, g_upper;
  ::Index nele_jac;
  ::Index nele_hess;
  Eval_F_CB eval_f;
  Eval_G_CB eval_g;
  Eval_Grad_F_CB eval_grad_f;
  Eval_Jac_G_CB eval_jac_g;
  Eval_H_CB eval_h;
  Intermediate_CB intermediate;
  // The native solver's entry points, or none (then only Ipopt's own solvers can be chosen).
  bool has_native;
  DcmMa27 native;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
};

namespace {

using Ipopt::IpoptApplication;
using Ipopt::SmartPtr;

// This thread's registry, made when first needed and kept until dcm_ipopt_forget_registry.
SmartPtr<Ipopt::RegisteredOptions>& thread_registry() {
  thread_local SmartPtr<Ipopt::RegisteredOptions> registry;
  return registry;
}

SmartPtr<Ipopt::RegisteredOptions> registered_options() {
  SmartPtr<Ipopt::RegisteredOptions>& registry = thread_registry();
  if (Ipopt::IsNull(registry)) {
    SmartPtr<IpoptApplication> full = new IpoptApplication(false);
    registry = full->RegOptions();
  }
  return registry;
}

// The native LDLᵀ as the sparse solver of one problem. Ipopt's TSymLinearSolver hands it the
// KKT matrix as triplets and asks for factorizations, solves and the inertia; it calls the
// native entry points in MA27's convention (all their state in the arrays kept here) and drives
// them as Ipopt's own MA27 interface drives MA27, with the same `ma27_*` options: more memory
// when the factorization asks for it, a higher pivot tolerance when Ipopt asks for quality,
// the inertia from INFO(15).
class NativeSolver : public Ipopt::SparseSymLinearSolverInterface {
 public:
  explicit NativeSolver(const DcmMa27& entry) : entry_(entry) {}

  bool InitializeImpl(const Ipopt::OptionsList& options, const std::string& prefix) override;
  Ipopt::ESymSolverStatus InitializeStructure(Ipopt::Index dim, Ipopt::Index nonzeros,
                                              const Ipopt::Index* ia,
                                              const Ipopt::Index* ja) override;
  double* GetValuesArrayPtr() override { return a_.get(); }
  Ipopt::ESymSolverStatus MultiSolve(bool new_matrix, const Ipopt::Index* ia,
                                     const Ipopt::Index* ja, Ipopt::Index nrhs, double* rhs,
                                     bool check_inertia, Ipopt::Index negative) override;
  Ipopt::Index NumberOfNegEVals() const override { return negative_; }
  bool IncreaseQuality() override;
  bool ProvidesInertia() const override { return true; }
  EMatrixFormat MatrixFormat() const override { return Triplet_Format; }

 private:
  Ipopt::ESymSolverStatus Factorize(const Ipopt::Index* ia, const Ipopt::Index* ja,
                                    bool check_inertia, Ipopt::Index negative);
  void Backsolve(Ipopt::Index nrhs, double* rhs);
  // Ipopt's timers for the linear algebra (print_timing_statistics), when it has them.
  Ipopt::TimedTask* Timer(Ipopt::TimedTask& (Ipopt::TimingStatistics::*task)()) const {
    return HaveIpData() ? &(IpData().TimingStats().*task)() : nullptr;
  }

  DcmMa27 entry_;
  ipfint icntl_[30];
  double cntl_[5];
  double pivtol_ = 1e-8, pivtolmax_ = 1e-4;
  double liw_factor_ = 5.0, la_factor_ = 5.0, meminc_factor_ = 2.0;
  bool skip_inertia_check_ = false, ignore_singularity_ = false;
  bool pivtol_changed_ = false, refactorize_ = false;
  ipfint n_ = 0, nz_ = 0, nsteps_ = 0, maxfrt_ = 0, liw_ = 0, la_ = 0;
  Ipopt::Index negative_ = 0;
  // Left uninitialised, as MA27's arrays are: the entry points write before they read.
  std::unique_ptr<ipfint[]> iw_, ikeep_;
  std::unique_ptr<double[]> a_;
  std::vector<double> w_;
};

bool NativeSolver::InitializeImpl(const Ipopt::OptionsList& options,
                                  const std::string& prefix) {
  options.GetNumericValue("ma27_pivtol", pivtol_, prefix);
  if (options.GetNumericValue("ma27_pivtolmax", pivtolmax_, prefix)) {
    if (pivtolmax_ < pivtol_) {
      THROW_EXCEPTION(Ipopt::OPTION_INVALID,
                      "Option \"ma27_pivtolmax\": This value must be between ma27_pivtol and 1.");
    }
  } else {
    pivtolmax_ = std::max(pivtolmax_, pivtol_);
  }
  options.GetNumericValue("ma27_liw_init_factor", liw_factor_, prefix);
  options.GetNumericValue("ma27_la_init_factor", la_factor_, prefix);
  options.GetNumericValue("ma27_meminc_factor", meminc_factor_, prefix);
  options.GetBoolValue("ma27_skip_inertia_check", skip_inertia_check_, prefix);
  options.GetBoolValue("ma27_ignore_singularity", ignore_singularity_, prefix);
  entry_.ma27id(icntl_, cntl_);
  icntl_[0] = 0;  // no messages
  icntl_[1] = 0;
  pivtol_changed_ = false;
  refactorize_ = false;
  return true;
}

Ipopt::ESymSolverStatus NativeSolver::InitializeStructure(Ipopt::Index dim,
                                                          Ipopt::Index nonzeros,
                                                          const Ipopt::Index* ia,
                                                          const Ipopt::Index* ja) {
  Ipopt::TimedTask* timer = Timer(&Ipopt::TimingStatistics::LinearSystemSymbolicFactorization);
  if (timer) timer->Start();
  n_ = dim;
  nz_ = nonzeros;
  liw_ = static_cast<ipfint>(2.0 * (2.0 * nz_ + 3.0 * n_ + 1.0));
  iw_.reset(new ipfint[liw_]);
  ikeep_.reset(new ipfint[3 * static_cast<size_t>(n_)]);
  std::unique_ptr<ipfint[]> iw1(new ipfint[2 * static_cast<size_t>(n_)]);
  ipfint iflag = 0, info[20];
  double ops;
  entry_.ma27ad(&n_, &nz_, ia, ja, iw_.get(), &liw_, ikeep_.get(), iw1.get(), &nsteps_, &iflag,
                icntl_, cntl_, info, &ops);
  if (info[0] != 0) {
    if (timer) timer->End();
    return Ipopt::SYMSOLVER_FATAL_ERROR;
  }
  // INFO(5) and INFO(6): the reals and integers the factor is expected to need.
  liw_ = static_cast<ipfint>(liw_factor_ * info[5]);
  iw_.reset(new ipfint[liw_]);
  la_ = std::max(nz_, static_cast<ipfint>(la_factor_ * info[4]));
  a_.reset(new double[la_]);
  if (timer) timer->End();
  return Ipopt::SYMSOLVER_SUCCESS;
}

Ipopt::ESymSolverStatus NativeSolver::MultiSolve(bool new_matrix, const Ipopt::Index* ia,
                                                 const Ipopt::Index* ja, Ipopt::Index nrhs,
                                                 double* rhs, bool check_inertia,
                                                 Ipopt::Index negative) {
  if (pivtol_changed_) {
    pivtol_changed_ = false;
    // A new pivot tolerance needs the matrix's values again.
    if (!new_matrix) {
      refactorize_ = true;
      return Ipopt::SYMSOLVER_CALL_AGAIN;
    }
  }
  if (new_matrix || refactorize_) {
    Ipopt::ESymSolverStatus status = Factorize(ia, ja, check_inertia, negative);
    if (status != Ipopt::SYMSOLVER_SUCCESS) return status;
    refactorize_ = false;
  }
  Backsolve(nrhs, rhs);
  return Ipopt::SYMSOLVER_SUCCESS;
}

Ipopt::ESymSolverStatus NativeSolver::Factorize(const Ipopt::Index* ia, const Ipopt::Index* ja,
                                                bool check_inertia, Ipopt::Index negative) {
  Ipopt::TimedTask* timer = Timer(&Ipopt::TimingStatistics::LinearSystemFactorization);
  if (timer) timer->Start();
  std::unique_ptr<ipfint[]> iw1(new ipfint[2 * static_cast<size_t>(n_)]);
  ipfint info[20];
  cntl_[0] = pivtol_;
  entry_.ma27bd(&n_, &nz_, ia, ja, a_.get(), &la_, iw_.get(), &liw_, ikeep_.get(), &nsteps_,
                &maxfrt_, iw1.get(), icntl_, cntl_, info);
  if (timer) timer->End();
  const ipfint flag = info[0];
  negative_ = info[14];
  if (flag == -3 || flag == -4) {
    // Too little room (INFO(2) says how much): more of both, and Ipopt gives the values again.
    if (flag == -3) {
      liw_ = static_cast<ipfint>(meminc_factor_ * info[1]);
      la_ = static_cast<ipfint>(meminc_factor_ * la_);
    } else {
      liw_ = static_cast<ipfint>(meminc_factor_ * liw_);
      la_ = static_cast<ipfint>(meminc_factor_ * info[1]);
    }
    iw_.reset(new ipfint[liw_]);
    a_.reset(new double[la_]);
    return Ipopt::SYMSOLVER_CALL_AGAIN;
  }
  if (flag == -5 || (flag == 3 && !ignore_singularity_)) return Ipopt::SYMSOLVER_SINGULAR;
  if (flag == 3) {
    negative_ += n_ - info[1];  // the zero eigenvalues count as negative: the inertia is off
  } else if (flag != 0) {
    return Ipopt::SYMSOLVER_FATAL_ERROR;
  }
  if (!skip_inertia_check_ && check_inertia && negative != negative_) {
    return Ipopt::SYMSOLVER_WRONG_INERTIA;
  }
  return Ipopt::SYMSOLVER_SUCCESS;
}

void NativeSolver::Backsolve(Ipopt::Index nrhs, double* rhs) {
  Ipopt::TimedTask* timer = Timer(&Ipopt::TimingStatistics::LinearSystemBackSolve);
  if (timer) timer->Start();
  w_.resize(std::max<ipfint>(maxfrt_, 1));
  std::unique_ptr<ipfint[]> iw1(new ipfint[std::max<ipfint>(nsteps_, 1)]);
  for (Ipopt::Index k = 0; k < nrhs; ++k) {
    entry_.ma27cd(&n_, a_.get(), &la_, iw_.get(), &liw_, w_.data(), &maxfrt_,
                  rhs + static_cast<size_t>(k) * n_, iw1.get(), &nsteps_, icntl_, cntl_);
  }
  if (timer) timer->End();
}

bool NativeSolver::IncreaseQuality() {
  if (pivtol_ == pivtolmax_) return false;
  pivtol_changed_ = true;
  pivtol_ = std::min(pivtolmax_, std::pow(pivtol_, 0.75));
  return true;
}

// Ipopt's augmented-system solver around the native solver, for one problem.
SmartPtr<Ipopt::AugSystemSolver> native_aug_system_solver(const DcmMa27& entry) {
  SmartPtr<Ipopt::SparseSymLinearSolverInterface> native = new NativeSolver(entry);
  SmartPtr<Ipopt::SymLinearSolver> solver = new Ipopt::TSymLinearSolver(native, NULL);
  return new Ipopt::StdAugSystemSolver(*solver);
}

// The problem as the C interface's callbacks describe it; the arrays are the caller's and
// live through the solve.
class CallbackNlp : public Ipopt::TNLP {
 public:
  struct Arrays {
    const ::Number* x_start;
    const ::Number* z_lower_start;
    const ::Number* z_upper_start;
    const ::Number* lambda_start;
    ::Number* x;
    ::Number* g;
    ::Number* objective;
    ::Number* lambda;
    ::Number* z_lower;
    ::Number* z_upper;
  };

  CallbackNlp(const ::DcmIpoptProblem& p, Arrays a, ::UserDataPtr user_data);

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override;
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override;
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z,
                          Ipopt::Number* z_L, Ipopt::Number* z_U, Ipopt::Index m,
                          bool init_lambda, Ipopt::Number* lambda) override;
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
              Ipopt::Number& obj_value) override;
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
                   Ipopt::Number* grad_f) override;
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m,
              Ipopt::Number* g) override;
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m,
                  Ipopt::Index nele_jac, Ipopt::Index* iRow, Ipopt::Index* jCol,
                  Ipopt::Number* values) override;
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor,
              Ipopt::Index m, const Ipopt::Number* lambda, bool new_lambda,
              Ipopt::Index nele_hess, Ipopt::Index* iRow, Ipopt::Index* jCol,
              Ipopt::Number* values) override;
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Ipopt::Index iter,
                             Ipopt::Number obj_value, Ipopt::Number inf_pr,
                             Ipopt::Number inf_du, Ipopt::Number mu, Ipopt::Number d_norm,
                             Ipopt::Number regularization_size, Ipopt::Number alpha_du,
                             Ipopt::Number alpha_pr, Ipopt::Index ls_trials,
                             const Ipopt::IpoptData* ip_data,
                             Ipopt::IpoptCalculatedQuantities* ip_cq) override;
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                         const Ipopt::Number* g, const Ipopt::Number* lambda,
                         Ipopt::Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities* ip_cq) override;

 private:
  // The callbacks' typedefs take `Number*` where Ipopt hands `const Number*`. The stock C
  // interface copies x and λ at every call in case a callback writes to them; ours (the
  // Rust layer's) only read them, so they get Ipopt's arrays as they are.
  static ::Number* in(const Ipopt::Number* values) { return const_cast<::Number*>(values); }

  const ::DcmIpoptProblem& p_;
  Arrays a_;
  ::UserDataPtr user_data_;
};

CallbackNlp::CallbackNlp(const DcmIpoptProblem& p, Arrays a, ::UserDataPtr user_data)
    : p_(p), a_(a), user_data_(user_data) {}

bool CallbackNlp::get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                               Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) {
  n = p_.n;
  m = p_.m;
  nnz_jac_g = p_.nele_jac;
  nnz_h_lag = p_.nele_hess;
  index_style = C_STYLE;
  return true;
}

bool CallbackNlp::get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u,
                                  Ipopt::Index m, Ipopt::Number* g_l, Ipopt::Number* g_u) {
  std::copy(p_.x_lower.begin(), p_.x_lower.begin() + n, x_l);
  std::copy(p_.x_upper.begin(), p_.x_upper.begin() + n, x_u);
  std::copy(p_.g_lower.begin(), p_.g_lower.begin() + m, g_l);
  std::copy(p_.g_upper.begin(), p_.g_upper.begin() + m, g_u);
  return true;
}

bool CallbackNlp::get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x,
                                     bool init_z, Ipopt::Number* z_L, Ipopt::Number* z_U,
                                     Ipopt::Index m, bool init_lambda, Ipopt::Number* lambda) {
  // As the C interface: a start Ipopt asks for and was not given fails the solve.
  bool given = true;
  if (init_x) std::copy(a_.x_start, a_.x_start + n, x);
  if (init_z) {
    if (a_.z_lower_start && a_.z_upper_start) {
      std::copy(a_.z_lower_start, a_.z_lower_start + n, z_L);
      std::copy(a_.z_upper_start, a_.z_upper_start + n, z_U);
    } else {
      given = false;
    }
  }
  if (init_lambda) {
    if (a_.lambda_start) {
      std::copy(a_.lambda_start, a_.lambda_start + m, lambda);
    } else {
      given = false;
    }
  }
  return given;
}

bool CallbackNlp::eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
                         Ipopt::Number& obj_value) {
  return p_.eval_f(n, in(x), new_x, &obj_value, user_data_) != 0;
}

bool CallbackNlp::eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
                              Ipopt::Number* grad_f) {
  return p_.eval_grad_f(n, in(x), new_x, grad_f, user_data_) != 0;
}

bool CallbackNlp::eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m,
                         Ipopt::Number* g) {
  return p_.eval_g(n, in(x), new_x, m, g, user_data_) != 0;
}

bool CallbackNlp::eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
                             Ipopt::Index m, Ipopt::Index nele_jac, Ipopt::Index* iRow,
                             Ipopt::Index* jCol, Ipopt::Number* values) {
  // Structure (x may be null, and is not read) or values, never both.
  return p_.eval_jac_g(n, in(x), new_x, m, nele_jac, iRow, jCol, values, user_data_) != 0;
}

bool CallbackNlp::eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x,
                         Ipopt::Number obj_factor, Ipopt::Index m, const Ipopt::Number* lambda,
                         bool new_lambda, Ipopt::Index nele_hess, Ipopt::Index* iRow,
                         Ipopt::Index* jCol, Ipopt::Number* values) {
  return p_.eval_h(n, in(x), new_x, obj_factor, m, in(lambda), new_lambda, nele_hess, iRow,
                   jCol, values, user_data_) != 0;
}

bool CallbackNlp::intermediate_callback(Ipopt::AlgorithmMode mode, Ipopt::Index iter,
                                        Ipopt::Number obj_value, Ipopt::Number inf_pr,
                                        Ipopt::Number inf_du, Ipopt::Number mu,
                                        Ipopt::Number d_norm, Ipopt::Number regularization_size,
                                        Ipopt::Number alpha_du, Ipopt::Number alpha_pr,
                                        Ipopt::Index ls_trials, const Ipopt::IpoptData*,
                                        Ipopt::IpoptCalculatedQuantities*) {
  if (!p_.intermediate) return true;
  return p_.intermediate(static_cast<::Index>(mode), iter, obj_value, inf_pr, inf_du, mu,
                         d_norm, regularization_size, alpha_du, alpha_pr, ls_trials,
                         user_data_) != 0;
}

void CallbackNlp::finalize_solution(Ipopt::SolverReturn, Ipopt::Index n,
                                    const Ipopt::Number* x, const Ipopt::Number* z_L,
                                    const Ipopt::Number* z_U, Ipopt::Index m,
                                    const Ipopt::Number* g, const Ipopt::Number* lambda,
                                    Ipopt::Number obj_value, const Ipopt::IpoptData*,
                                    Ipopt::IpoptCalculatedQuantities*) {
  if (a_.x) std::copy(x, x + n, a_.x);
  if (a_.z_lower) std::copy(z_L, z_L + n, a_.z_lower);
  if (a_.z_upper) std::copy(z_U, z_U + n, a_.z_upper);
  if (a_.g) std::copy(g, g + m, a_.g);
  if (a_.lambda) std::copy(lambda, lambda + m, a_.lambda);
  if (a_.objective) *a_.objective = obj_value;
}

}  // namespace

extern "C" {

// CreateIpoptProblem's contract, with the intermediate callback given here, and the native
// solver's entry points for `linear_solver custom` (or null: then Ipopt's own solvers only).
// Null when the arguments are not a problem, or on any failure.
DcmIpoptProblem* dcm_ipopt_create(::Index n, const ::Number* x_L, const ::Number* x_U,
                                  ::Index m, const ::Number* g_L, const ::Number* g_U,
                                  ::Index nele_jac, ::Index nele_hess, Eval_F_CB eval_f,
                                  Eval_G_CB eval_g, Eval_Grad_F_CB eval_grad_f,
                                  Eval_Jac_G_CB eval_jac_g, Eval_H_CB eval_h,
                                  Intermediate_CB intermediate, const DcmMa27* native) {
  if (n < 1 || m < 0 || !x_L || !x_U || (m > 0 && (!g_L || !g_U)) || nele_jac < 0 ||
      nele_hess < 0 || !eval_f || !eval_grad_f || !eval_g || !eval_jac_g || !eval_h ||
      (native && (!native->ma27id || !native->ma27ad || !native->ma27bd || !native->ma27cd))) {
    return nullptr;
  }
  try {
    DcmIpoptProblem* p = new DcmIpoptProblem;
    p->n = n;
    p->m = m;
    p->x_lower.assign(x_L, x_L + n);
    p->x_upper.assign(x_U, x_U + n);
    if (m > 0) {
      p->g_lower.assign(g_L, g_L + m);
      p->g_upper.assign(g_U, g_U + m);
    }
    p->nele_jac = nele_jac;
    p->nele_hess = nele_hess;
    p->eval_f = eval_f;
    p->eval_g = eval_g;
    p->eval_grad_f = eval_grad_f;
    p->eval_jac_g = eval_jac_g;
    p->eval_h = eval_h;
    p->intermediate = intermediate;
    p->has_native = native != nullptr;
    if (native) p->native = *native;
    // What IpoptApplication's own constructor makes, around the thread's registry: a
    // journalist with the console journal (silent until Initialize reads print_level).
    SmartPtr<Ipopt::RegisteredOptions> registry = registered_options();
    SmartPtr<Ipopt::Journalist> journalist = new Ipopt::Journalist();
    SmartPtr<Ipopt::Journal> console =
        journalist->AddFileJournal("console", "stdout", Ipopt::J_ITERSUMMARY);
    console->SetPrintLevel(Ipopt::J_DBG, Ipopt::J_NONE);
    SmartPtr<Ipopt::OptionsList> options = new Ipopt::OptionsList(registry, journalist);
    p->app = new IpoptApplication(registry, options, journalist);
    p->app->RethrowNonIpoptException(false);
    return p;
  } catch (...) {
    return nullptr;
  }
}

// Drops this thread's registry (the next problem made on the thread makes it again); the
// problems alive on the thread keep theirs until they are freed.
void dcm_ipopt_forget_registry() {
  try {
    thread_registry() = nullptr;
  } catch (...) {
  }
}

// Whether this thread holds a registry (for tests).
int dcm_ipopt_thread_has_registry() { return Ipopt::IsValid(thread_registry()) ? 1 : 0; }

void dcm_ipopt_free(DcmIpoptProblem* p) {
  try {
    delete p;
  } catch (...) {
  }
}

// AddIpopt*Option, and with `fixed` the value cannot be replaced afterwards: Ipopt keeps it
// when an options file sets the option again (it warns at J_WARNING and reads on).
::Bool dcm_ipopt_add_str_option(DcmIpoptProblem* p, const char* key, const char* value,
                                ::Bool fixed) {
  try {
    return p->app->Options()->SetStringValue(key, value, !fixed);
  } catch (...) {
    return 0;
  }
}

::Bool dcm_ipopt_add_num_option(DcmIpoptProblem* p, const char* key, ::Number value,
                                ::Bool fixed) {
  try {
    return p->app->Options()->SetNumericValue(key, value, !fixed);
  } catch (...) {
    return 0;
  }
}

::Bool dcm_ipopt_add_int_option(DcmIpoptProblem* p, const char* key, ::Int value,
                                ::Bool fixed) {
  try {
    return p->app->Options()->SetIntegerValue(key, value, !fixed);
  } catch (...) {
    return 0;
  }
}

// The index of the first of `names` (Ipopt's options) that the options file at `path` sets,
// as Ipopt's own reader reads it (its tokens, quotes and comments); -1 for none, or for a file
// Ipopt will refuse anyway (Initialize then says why).
int dcm_ipopt_options_file_sets(const char* path, const char* const* names, int count) {
  try {
    std::ifstream file(path);
    if (!file) return -1;
    SmartPtr<Ipopt::Journalist> silent = new Ipopt::Journalist();
    SmartPtr<Ipopt::OptionsList> read = new Ipopt::OptionsList(registered_options(), silent);
    if (!read->ReadFromStream(*silent, file)) return -1;
    SmartPtr<Ipopt::RegisteredOptions> registry = registered_options();
    for (int i = 0; i < count; ++i) {
      SmartPtr<const Ipopt::RegisteredOption> option = registry->GetOption(names[i]);
      if (Ipopt::IsNull(option)) continue;
      std::string text;
      ::Number number;
      ::Index integer;
      bool set = option->Type() == Ipopt::OT_Number    ? read->GetNumericValue(names[i], number, "")
                 : option->Type() == Ipopt::OT_Integer ? read->GetIntegerValue(names[i], integer, "")
                                                       : read->GetStringValue(names[i], text, "");
      if (set) return i;
    }
    return -1;
  } catch (...) {
    return -1;
  }
}

// Initialize: reads the options file and opens the journals. An ApplicationReturnStatus.
int dcm_ipopt_initialize(DcmIpoptProblem* p) {
  try {
    return p->app->Initialize();
  } catch (...) {
    return Ipopt::NonIpopt_Exception_Thrown;
  }
}

// The value Ipopt will use for a string option (after dcm_ipopt_initialize), NUL-terminated
// into `out` of `len` bytes; whether it fit.
::Bool dcm_ipopt_str_option(DcmIpoptProblem* p, const char* key, char* out, int len) {
  try {
    std::string value;
    p->app->Options()->GetStringValue(key, value, "");
    if (len < 1 || value.size() >= static_cast<size_t>(len)) return 0;
    std::copy(value.begin(), value.end(), out);
    out[value.size()] = '\0';
    return 1;
  } catch (...) {
    return 0;
  }
}

::Bool dcm_ipopt_open_output_file(DcmIpoptProblem* p, const char* file, ::Int print_level) {
  try {
    return p->app->OpenOutputFile(file, static_cast<Ipopt::EJournalLevel>(print_level));
  } catch (...) {
    return 0;
  }
}

// IpoptSolve's contract, after dcm_ipopt_initialize: x holds the start and receives the
// solution; the multipliers, when given, start a warm start and receive the final ones.
int dcm_ipopt_solve(DcmIpoptProblem* p, ::Number* x, ::Number* g, ::Number* obj_val,
                    ::Number* mult_g, ::Number* mult_x_L, ::Number* mult_x_U,
                    ::UserDataPtr user_data) {
  try {
    if (!x) return Ipopt::Invalid_Problem_Definition;
    // The starts are copied: Ipopt writes the solution into the same arrays.
    std::vector<::Number> x0(x, x + p->n);
    std::vector<::Number> lambda0, zl0, zu0;
    if (mult_g) lambda0.assign(mult_g, mult_g + p->m);
    if (mult_x_L) zl0.assign(mult_x_L, mult_x_L + p->n);
    if (mult_x_U) zu0.assign(mult_x_U, mult_x_U + p->n);
    CallbackNlp::Arrays arrays = {
        x0.data(),
        mult_x_L ? zl0.data() : nullptr,
        mult_x_U ? zu0.data() : nullptr,
        mult_g ? lambda0.data() : nullptr,
        x,
        g,
        obj_val,
        mult_g,
        mult_x_L,
        mult_x_U,
    };
    SmartPtr<Ipopt::TNLP> tnlp = new CallbackNlp(*p, arrays, user_data);
    // What OptimizeTNLP does, with a builder that knows this problem's native solver (used
    // only under `linear_solver custom`).
    SmartPtr<Ipopt::NLP> nlp = new Ipopt::TNLPAdapter(tnlp, ConstPtr(p->app->Jnlst()));
    SmartPtr<Ipopt::AlgorithmBuilder> builder =
        new Ipopt::AlgorithmBuilder(p->has_native ? native_aug_system_solver(p->native)
                                                   : SmartPtr<Ipopt::AugSystemSolver>());
    return p->app->OptimizeNLP(nlp, builder);
  } catch (Ipopt::IpoptException&) {
    return Ipopt::Unrecoverable_Exception;
  } catch (...) {
    return Ipopt::NonIpopt_Exception_Thrown;
  }
}

}  // extern "C"
