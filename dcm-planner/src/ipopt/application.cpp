// Ipopt 3.11's C interface, with one difference: the registry of Ipopt's options is made once
// per thread instead of once per problem.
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
// No C++ exception leaves this file: every entry point catches them all.

#include "IpIpoptApplication.hpp"
#include "IpTNLP.hpp"
#include "IpStdCInterface.h"

#include <algorithm>
#include <string>
#include <vector>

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
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
};

namespace {

using Ipopt::IpoptApplication;
using Ipopt::SmartPtr;

SmartPtr<Ipopt::RegisteredOptions> registered_options() {
  thread_local SmartPtr<Ipopt::RegisteredOptions> registry;
  if (Ipopt::IsNull(registry)) {
    SmartPtr<IpoptApplication> full = new IpoptApplication(false);
    registry = full->RegOptions();
  }
  return registry;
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

// CreateIpoptProblem's contract, with the intermediate callback given here. Null when the
// arguments are not a problem, or on any failure.
DcmIpoptProblem* dcm_ipopt_create(::Index n, const ::Number* x_L, const ::Number* x_U,
                                  ::Index m, const ::Number* g_L, const ::Number* g_U,
                                  ::Index nele_jac, ::Index nele_hess, Eval_F_CB eval_f,
                                  Eval_G_CB eval_g, Eval_Grad_F_CB eval_grad_f,
                                  Eval_Jac_G_CB eval_jac_g, Eval_H_CB eval_h,
                                  Intermediate_CB intermediate) {
  if (n < 1 || m < 0 || !x_L || !x_U || (m > 0 && (!g_L || !g_U)) || nele_jac < 0 ||
      nele_hess < 0 || !eval_f || !eval_grad_f || !eval_g || !eval_jac_g || !eval_h) {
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

void dcm_ipopt_free(DcmIpoptProblem* p) {
  try {
    delete p;
  } catch (...) {
  }
}

::Bool dcm_ipopt_add_str_option(DcmIpoptProblem* p, const char* key, const char* value) {
  try {
    return p->app->Options()->SetStringValue(key, value);
  } catch (...) {
    return 0;
  }
}

::Bool dcm_ipopt_add_num_option(DcmIpoptProblem* p, const char* key, ::Number value) {
  try {
    return p->app->Options()->SetNumericValue(key, value);
  } catch (...) {
    return 0;
  }
}

::Bool dcm_ipopt_add_int_option(DcmIpoptProblem* p, const char* key, ::Int value) {
  try {
    return p->app->Options()->SetIntegerValue(key, value);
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

// IpoptSolve's contract: x holds the start and receives the solution; the multipliers, when
// given, start a warm start and receive the final ones.
int dcm_ipopt_solve(DcmIpoptProblem* p, ::Number* x, ::Number* g, ::Number* obj_val,
                    ::Number* mult_g, ::Number* mult_x_L, ::Number* mult_x_U,
                    ::UserDataPtr user_data) {
  try {
    Ipopt::ApplicationReturnStatus status = p->app->Initialize();
    if (status != Ipopt::Solve_Succeeded) return status;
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
    SmartPtr<Ipopt::TNLP> nlp = new CallbackNlp(*p, arrays, user_data);
    return p->app->OptimizeTNLP(nlp);
  } catch (Ipopt::IpoptException&) {
    return Ipopt::Unrecoverable_Exception;
  } catch (...) {
    return Ipopt::NonIpopt_Exception_Thrown;
  }
}

}  // extern "C"
