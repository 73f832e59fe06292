// Declarations of Ipopt 3.11's linear-solver classes, which Debian's coinor-libipopt-dev does
// not install (IpAlgStrategy.hpp, IpSymLinearSolver.hpp, IpSparseSymLinearSolverInterface.hpp,
// IpTSymLinearSolver.hpp, IpAugSystemSolver.hpp, IpStdAugSystemSolver.hpp, IpAlgBuilder.hpp).
//
// Why: Ipopt's AlgorithmBuilder takes an application's own linear solver for one problem
// (option `linear_solver custom`), which is how application.cpp installs the native LDLᵀ per
// problem instead of in the process-wide MA27 slot. Everything here is defined in libipopt.so
// (3.11.x); this file only declares it, ABI-identical to 3.11.9: the same bases, members in
// the same order and the same virtual functions in the same order. Checked against the
// library itself: its vtables (`objdump -R` on "vtable for Ipopt::Ma27TSolverInterface" lists
// the 12 slots of SparseSymLinearSolverInterface in the order below), its exported symbols
// (`nm -DC libipopt.so`: the constructors and destructors used here) and the sizes its own
// BuildBasicAlgorithm and OptimizeNLP allocate (`operator new` of 0x88, 0xf0 and 0x18 bytes),
// which the static_asserts below repeat. Members are only declared, never touched here.

#ifndef DCM_IPOPT311_LINEAR_SOLVER_HPP
#define DCM_IPOPT311_LINEAR_SOLVER_HPP

#include "IpIpoptCalculatedQuantities.hpp"
#include "IpIpoptData.hpp"
#include "IpIpoptNLP.hpp"
#include "IpJournalist.hpp"
#include "IpOptionsList.hpp"
#include "IpSymMatrix.hpp"
#include "IpTaggedObject.hpp"

#include <list>
#include <string>
#include <vector>

namespace Ipopt {

class IpoptAlgorithm;
class NLP;
class TripletToCSRConverter;
class CompoundSymMatrixSpace;
class SumSymMatrixSpace;
class DiagMatrixSpace;
class IdentityMatrixSpace;
class CompoundVectorSpace;
class CompoundSymMatrix;

// IpAlgStrategy.hpp: the base of every part of the algorithm. Its inline members are Ipopt's.
class AlgorithmStrategyObject : public ReferencedObject {
 public:
  AlgorithmStrategyObject() : initialize_called_(false) {}
  virtual ~AlgorithmStrategyObject() {}
  bool Initialize(const Journalist& jnlst, IpoptNLP& ip_nlp, IpoptData& ip_data,
                  IpoptCalculatedQuantities& ip_cq, const OptionsList& options,
                  const std::string& prefix) {
    initialize_called_ = true;
    jnlst_ = &jnlst;
    ip_nlp_ = &ip_nlp;
    ip_data_ = &ip_data;
    ip_cq_ = &ip_cq;
    bool retval = InitializeImpl(options, prefix);
    if (!retval) initialize_called_ = false;
    return retval;
  }
  bool ReducedInitialize(const Journalist& jnlst, const OptionsList& options,
                         const std::string& prefix) {
    initialize_called_ = true;
    jnlst_ = &jnlst;
    ip_nlp_ = NULL;
    ip_data_ = NULL;
    ip_cq_ = NULL;
    bool retval = InitializeImpl(options, prefix);
    if (!retval) initialize_called_ = false;
    return retval;
  }

 protected:
  virtual bool InitializeImpl(const OptionsList& options, const std::string& prefix) = 0;
  const Journalist& Jnlst() const { return *jnlst_; }
  IpoptData& IpData() const { return *ip_data_; }
  bool HaveIpData() const { return IsValid(ip_data_); }

 private:
  AlgorithmStrategyObject(const AlgorithmStrategyObject&);
  void operator=(const AlgorithmStrategyObject&);
  SmartPtr<const Journalist> jnlst_;
  SmartPtr<IpoptNLP> ip_nlp_;
  SmartPtr<IpoptData> ip_data_;
  SmartPtr<IpoptCalculatedQuantities> ip_cq_;
  bool initialize_called_;
};

// IpSymLinearSolver.hpp
enum ESymSolverStatus {
  SYMSOLVER_SUCCESS,
  SYMSOLVER_SINGULAR,
  SYMSOLVER_WRONG_INERTIA,
  SYMSOLVER_CALL_AGAIN,
  SYMSOLVER_FATAL_ERROR
};

class SymLinearSolver : public AlgorithmStrategyObject {
 public:
  SymLinearSolver() {}
  virtual ~SymLinearSolver() {}
  virtual bool InitializeImpl(const OptionsList& options, const std::string& prefix) = 0;
  virtual ESymSolverStatus MultiSolve(const SymMatrix& A,
                                      std::vector<SmartPtr<const Vector> >& rhsV,
                                      std::vector<SmartPtr<Vector> >& solV, bool check_NegEVals,
                                      Index numberOfNegEVals) = 0;
  virtual Index NumberOfNegEVals() const = 0;
  virtual bool IncreaseQuality() = 0;
  virtual bool ProvidesInertia() const = 0;
};

// IpSparseSymLinearSolverInterface.hpp: what a sparse solver gives TSymLinearSolver. The
// two inline members are Ipopt's.
class SparseSymLinearSolverInterface : public AlgorithmStrategyObject {
 public:
  enum EMatrixFormat {
    Triplet_Format,
    CSR_Format_0_Offset,
    CSR_Format_1_Offset,
    CSR_Full_Format_0_Offset,
    CSR_Full_Format_1_Offset
  };
  SparseSymLinearSolverInterface() {}
  virtual ~SparseSymLinearSolverInterface() {}
  virtual bool InitializeImpl(const OptionsList& options, const std::string& prefix) = 0;
  virtual ESymSolverStatus InitializeStructure(Index dim, Index nonzeros, const Index* ia,
                                               const Index* ja) = 0;
  virtual double* GetValuesArrayPtr() = 0;
  virtual ESymSolverStatus MultiSolve(bool new_matrix, const Index* ia, const Index* ja,
                                      Index nrhs, double* rhs_vals, bool check_NegEVals,
                                      Index numberOfNegEVals) = 0;
  virtual Index NumberOfNegEVals() const = 0;
  virtual bool IncreaseQuality() = 0;
  virtual bool ProvidesInertia() const = 0;
  virtual EMatrixFormat MatrixFormat() const = 0;
  virtual bool ProvidesDegeneracyDetection() const { return false; }
  virtual ESymSolverStatus DetermineDependentRows(const Index* ia, const Index* ja,
                                                  std::list<Index>& c_deps) {
    return SYMSOLVER_FATAL_ERROR;
  }
};

// IpTSymScalingMethod.hpp (only passed as a null pointer here).
class TSymScalingMethod : public AlgorithmStrategyObject {
 public:
  TSymScalingMethod() {}
  ~TSymScalingMethod() {}
  virtual bool InitializeImpl(const OptionsList& options, const std::string& prefix) = 0;
  virtual bool ComputeSymTScalingFactors(Index n, Index nnz, const Index* airn,
                                         const Index* ajcn, const double* a,
                                         double* scaling_factors) = 0;

 private:
  TSymScalingMethod(const TSymScalingMethod&);
  void operator=(const TSymScalingMethod&);
};

// IpTSymLinearSolver.hpp: a SymLinearSolver around a SparseSymLinearSolverInterface.
class TSymLinearSolver : public SymLinearSolver {
 public:
  TSymLinearSolver(SmartPtr<SparseSymLinearSolverInterface> solver_interface,
                   SmartPtr<TSymScalingMethod> scaling_method);
  virtual ~TSymLinearSolver();
  bool InitializeImpl(const OptionsList& options, const std::string& prefix);
  virtual ESymSolverStatus MultiSolve(const SymMatrix& A,
                                      std::vector<SmartPtr<const Vector> >& rhsV,
                                      std::vector<SmartPtr<Vector> >& solV, bool check_NegEVals,
                                      Index numberOfNegEVals);
  virtual Index NumberOfNegEVals() const;
  virtual bool IncreaseQuality();
  virtual bool ProvidesInertia() const;

 private:
  TSymLinearSolver();
  TSymLinearSolver(const TSymLinearSolver&);
  void operator=(const TSymLinearSolver&);
  TaggedObject::Tag atag_;
  Index dim_;
  Index nonzeros_triplet_;
  Index nonzeros_compressed_;
  bool have_structure_;
  bool linear_scaling_on_demand_;
  bool initialized_;
  SmartPtr<SparseSymLinearSolverInterface> solver_interface_;
  SmartPtr<TSymScalingMethod> scaling_method_;
  double* scaling_factors_;
  bool use_scaling_;
  bool just_switched_on_scaling_;
  Index* airn_;
  Index* ajcn_;
  SmartPtr<TripletToCSRConverter> triplet_to_csr_converter_;
  SparseSymLinearSolverInterface::EMatrixFormat matrix_format_;
  bool warm_start_same_structure_;
};

// IpAugSystemSolver.hpp: the solver of the augmented (KKT) system. Declared, not defined
// here: only StdAugSystemSolver below is made, by its constructor in the library.
class AugSystemSolver : public AlgorithmStrategyObject {
 public:
  AugSystemSolver() {}
  virtual ~AugSystemSolver() {}
  virtual bool InitializeImpl(const OptionsList& options, const std::string& prefix) = 0;
  virtual ESymSolverStatus Solve(const SymMatrix* W, double W_factor, const Vector* D_x,
                                 double delta_x, const Vector* D_s, double delta_s,
                                 const Matrix* J_c, const Vector* D_c, double delta_c,
                                 const Matrix* J_d, const Vector* D_d, double delta_d,
                                 const Vector& rhs_x, const Vector& rhs_s, const Vector& rhs_c,
                                 const Vector& rhs_d, Vector& sol_x, Vector& sol_s,
                                 Vector& sol_c, Vector& sol_d, bool check_NegEVals,
                                 Index numberOfNegEVals);
  virtual ESymSolverStatus MultiSolve(
      const SymMatrix* W, double W_factor, const Vector* D_x, double delta_x, const Vector* D_s,
      double delta_s, const Matrix* J_c, const Vector* D_c, double delta_c, const Matrix* J_d,
      const Vector* D_d, double delta_d, std::vector<SmartPtr<const Vector> >& rhs_xV,
      std::vector<SmartPtr<const Vector> >& rhs_sV, std::vector<SmartPtr<const Vector> >& rhs_cV,
      std::vector<SmartPtr<const Vector> >& rhs_dV, std::vector<SmartPtr<Vector> >& sol_xV,
      std::vector<SmartPtr<Vector> >& sol_sV, std::vector<SmartPtr<Vector> >& sol_cV,
      std::vector<SmartPtr<Vector> >& sol_dV, bool check_NegEVals, Index numberOfNegEVals);
  virtual Index NumberOfNegEVals() const = 0;
  virtual bool ProvidesInertia() const = 0;
  virtual bool IncreaseQuality() = 0;

 private:
  AugSystemSolver(const AugSystemSolver&);
  void operator=(const AugSystemSolver&);
};

// IpStdAugSystemSolver.hpp: assembles the augmented system for a SymLinearSolver.
class StdAugSystemSolver : public AugSystemSolver {
 public:
  StdAugSystemSolver(SymLinearSolver& LinSolver);
  virtual ~StdAugSystemSolver();
  bool InitializeImpl(const OptionsList& options, const std::string& prefix);
  virtual ESymSolverStatus MultiSolve(
      const SymMatrix* W, double W_factor, const Vector* D_x, double delta_x, const Vector* D_s,
      double delta_s, const Matrix* J_c, const Vector* D_c, double delta_c, const Matrix* J_d,
      const Vector* D_d, double delta_d, std::vector<SmartPtr<const Vector> >& rhs_xV,
      std::vector<SmartPtr<const Vector> >& rhs_sV, std::vector<SmartPtr<const Vector> >& rhs_cV,
      std::vector<SmartPtr<const Vector> >& rhs_dV, std::vector<SmartPtr<Vector> >& sol_xV,
      std::vector<SmartPtr<Vector> >& sol_sV, std::vector<SmartPtr<Vector> >& sol_cV,
      std::vector<SmartPtr<Vector> >& sol_dV, bool check_NegEVals, Index numberOfNegEVals);
  virtual Index NumberOfNegEVals() const;
  virtual bool ProvidesInertia() const;
  virtual bool IncreaseQuality();

 private:
  StdAugSystemSolver();
  StdAugSystemSolver(const StdAugSystemSolver&);
  void operator=(const StdAugSystemSolver&);
  SmartPtr<SymLinearSolver> linsolver_;
  SmartPtr<CompoundSymMatrixSpace> augmented_system_space_;
  SmartPtr<SumSymMatrixSpace> sumsym_space_x_;
  SmartPtr<DiagMatrixSpace> diag_space_x_;
  SmartPtr<DiagMatrixSpace> diag_space_s_;
  SmartPtr<DiagMatrixSpace> diag_space_c_;
  SmartPtr<IdentityMatrixSpace> ident_space_ds_;
  SmartPtr<DiagMatrixSpace> diag_space_d_;
  SmartPtr<CompoundVectorSpace> augmented_vector_space_;
  TaggedObject::Tag w_tag_;
  double w_factor_;
  TaggedObject::Tag d_x_tag_;
  double delta_x_;
  TaggedObject::Tag d_s_tag_;
  double delta_s_;
  TaggedObject::Tag j_c_tag_;
  TaggedObject::Tag d_c_tag_;
  double delta_c_;
  TaggedObject::Tag j_d_tag_;
  TaggedObject::Tag d_d_tag_;
  double delta_d_;
  TaggedObject::Tag augsys_tag_;
  SmartPtr<CompoundSymMatrix> augmented_system_;
  SmartPtr<const SymMatrix> old_w_;
  bool warm_start_same_structure_;
};

// IpAlgBuilder.hpp: builds the algorithm; with `linear_solver custom` it uses custom_solver.
class AlgorithmBuilder : public ReferencedObject {
 public:
  AlgorithmBuilder(SmartPtr<AugSystemSolver> custom_solver = NULL);
  virtual ~AlgorithmBuilder() {}
  virtual void BuildIpoptObjects(const Journalist& jnlst, const OptionsList& options,
                                 const std::string& prefix, const SmartPtr<NLP>& nlp,
                                 SmartPtr<IpoptNLP>& ip_nlp, SmartPtr<IpoptData>& ip_data,
                                 SmartPtr<IpoptCalculatedQuantities>& ip_cq);
  virtual SmartPtr<IpoptAlgorithm> BuildBasicAlgorithm(const Journalist& jnlst,
                                                       const OptionsList& options,
                                                       const std::string& prefix);

 private:
  AlgorithmBuilder(const AlgorithmBuilder&);
  void operator=(const AlgorithmBuilder&);
  SmartPtr<AugSystemSolver> custom_solver_;
};

// The sizes libipopt.so 3.11.9 allocates for these classes (its `operator new` calls).
static_assert(sizeof(TSymLinearSolver) == 0x88, "TSymLinearSolver is not 3.11's");
static_assert(sizeof(StdAugSystemSolver) == 0xf0, "StdAugSystemSolver is not 3.11's");
static_assert(sizeof(AlgorithmBuilder) == 0x18, "AlgorithmBuilder is not 3.11's");

}  // namespace Ipopt

#endif
