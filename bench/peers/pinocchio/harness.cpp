// Pinocchio 4.1.0 behind the C API of harness.h, for the `pinocchio` feature
// of the bench crate (bench/build.rs compiles this file with the cc crate).
//
// Compiled without PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION: every algorithm
// timed here is Pinocchio's header templates instantiated in this file and
// compiled with its flags (-O3 -march=native -DNDEBUG, like the CasADi C of
// bench/peers/c), Pinocchio's header-only use; the explicit instantiations
// inside libpinocchio_default (built by the wheel with GCC 14 for generic
// x86-64) are not what is timed. The URDF parser is Pinocchio's header code on
// urdfdom (liburdfdom_model) and libpinocchio_parsers.

#include "harness.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>

namespace
{
  using Vec = Eigen::Map<const Eigen::VectorXd>;
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  // A copy of a column-major matrix into a caller's row-major array.
  template<typename M>
  void copy_out(const Eigen::MatrixBase<M> & m, double * out)
  {
    Eigen::Map<RowMajor>(out, m.rows(), m.cols()) = m;
  }

  void copy_out_vec(const Eigen::VectorXd & v, double * out)
  {
    Eigen::Map<Eigen::VectorXd>(out, v.size()) = v;
  }
} // namespace

struct pin_handle
{
  pinocchio::Model model;
  pinocchio::Data data;
  // computeFrameJacobian's output, 6 × nv, zero outside the frame's supporting joints.
  pinocchio::Data::Matrix6x J;
  long j_frame = -1;
  std::string error;

  explicit pin_handle(pinocchio::Model && m)
  : model(std::move(m))
  , data(model)
  , J(pinocchio::Data::Matrix6x::Zero(6, model.nv))
  {
  }
};

template<typename F>
static int guarded(pin_handle * h, F && f)
{
  try
  {
    f();
    h->error.clear();
    return 0;
  }
  catch (const std::exception & e)
  {
    h->error = e.what();
    return -1;
  }
  catch (...)
  {
    h->error = "unknown C++ exception";
    return -1;
  }
}

extern "C" {

pin_handle * pin_load(const char * urdf_path, char * err, unsigned long err_len)
{
  std::string why;
  try
  {
    pinocchio::Model model;
    pinocchio::urdf::buildModel(std::string(urdf_path), model);
    return new pin_handle(std::move(model));
  }
  catch (const std::exception & e)
  {
    why = e.what();
  }
  catch (...)
  {
    why = "unknown C++ exception";
  }
  if (err != nullptr && err_len > 0)
  {
    const std::size_t n = std::min<std::size_t>(why.size(), err_len - 1);
    std::memcpy(err, why.data(), n);
    err[n] = '\0';
  }
  return nullptr;
}

void pin_free(pin_handle * h)
{
  delete h;
}

long pin_nq(const pin_handle * h)
{
  return h->model.nq;
}

long pin_nv(const pin_handle * h)
{
  return h->model.nv;
}

long pin_nframes(const pin_handle * h)
{
  return static_cast<long>(h->model.nframes);
}

long pin_frame_id(const pin_handle * h, const char * name)
{
  const std::string n(name);
  if (h->model.existFrame(n, pinocchio::BODY))
    return static_cast<long>(h->model.getFrameId(n, pinocchio::BODY));
  if (h->model.existFrame(n))
    return static_cast<long>(h->model.getFrameId(n));
  return -1;
}

const char * pin_last_error(const pin_handle * h)
{
  return h->error.c_str();
}

int pin_q_from_angles(const pin_handle * h, const double * angles, double * q_out)
{
  const pinocchio::Model & m = h->model;
  for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(m.njoints); ++j)
  {
    const int iq = m.idx_qs[j], iv = m.idx_vs[j], nq = m.nqs[j], nv = m.nvs[j];
    if (nv == 0)
      continue;
    if (nv != 1)
      return -1;
    if (nq == 2) // continuous (JointModelRUB*): (cos θ, sin θ)
    {
      q_out[iq] = std::cos(angles[iv]);
      q_out[iq + 1] = std::sin(angles[iv]);
    }
    else
      q_out[iq] = angles[iv];
  }
  return 0;
}

static int crba(pin_handle * h, const double * q, pinocchio::Convention convention, double * M_out)
{
  return guarded(h, [&] {
    pinocchio::crba(h->model, h->data, Vec(q, h->model.nq), convention);
    if (M_out != nullptr)
    {
      Eigen::MatrixXd & M = h->data.M;
      M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
      copy_out(M, M_out);
    }
  });
}

int pin_crba(pin_handle * h, const double * q, double * M_out)
{
  return crba(h, q, pinocchio::Convention::LOCAL, M_out);
}

int pin_crba_world(pin_handle * h, const double * q, double * M_out)
{
  return crba(h, q, pinocchio::Convention::WORLD, M_out);
}

int pin_rnea(pin_handle * h, const double * q, const double * v, const double * a, double * tau_out)
{
  return guarded(h, [&] {
    const int nq = h->model.nq, nv = h->model.nv;
    pinocchio::rnea(h->model, h->data, Vec(q, nq), Vec(v, nv), Vec(a, nv));
    if (tau_out != nullptr)
      copy_out_vec(h->data.tau, tau_out);
  });
}

static int aba(
  pin_handle * h,
  const double * q,
  const double * v,
  const double * tau,
  pinocchio::Convention convention,
  double * a_out)
{
  return guarded(h, [&] {
    const int nq = h->model.nq, nv = h->model.nv;
    pinocchio::aba(h->model, h->data, Vec(q, nq), Vec(v, nv), Vec(tau, nv), convention);
    if (a_out != nullptr)
      copy_out_vec(h->data.ddq, a_out);
  });
}

int pin_aba(pin_handle * h, const double * q, const double * v, const double * tau, double * a_out)
{
  return aba(h, q, v, tau, pinocchio::Convention::LOCAL, a_out);
}

int pin_aba_world(pin_handle * h, const double * q, const double * v, const double * tau, double * a_out)
{
  return aba(h, q, v, tau, pinocchio::Convention::WORLD, a_out);
}

int pin_gravity(pin_handle * h, const double * q, double * g_out)
{
  return guarded(h, [&] {
    pinocchio::computeGeneralizedGravity(h->model, h->data, Vec(q, h->model.nq));
    if (g_out != nullptr)
      copy_out_vec(h->data.g, g_out);
  });
}

int pin_frame_jacobian(pin_handle * h, const double * q, long frame_id, double * J_out)
{
  return guarded(h, [&] {
    if (frame_id < 0 || frame_id >= static_cast<long>(h->model.nframes))
      throw std::invalid_argument("frame index out of range: " + std::to_string(frame_id));
    if (frame_id != h->j_frame) // another frame: other columns may be non-zero
    {
      h->J.setZero();
      h->j_frame = frame_id;
    }
    pinocchio::computeFrameJacobian(
      h->model, h->data, Vec(q, h->model.nq), static_cast<pinocchio::FrameIndex>(frame_id),
      pinocchio::LOCAL, h->J);
    if (J_out != nullptr)
      copy_out(h->J, J_out);
  });
}

} // extern "C"
