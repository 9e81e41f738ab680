/* The C API of harness.cpp: Pinocchio 4.1.0 on a URDF, for bench/src/pinocchio.rs.
 *
 * A handle holds a pinocchio::Model built by pinocchio::urdf::buildModel(path,
 * model) (fixed base: no root joint, mimic joints not followed, as Python's
 * pinocchio.buildModelFromUrdf(path)) and its pinocchio::Data, allocated once.
 *
 * Coordinates: q is Pinocchio's configuration vector (length pin_nq), v, a, tau
 * are tangent vectors (length pin_nv). A continuous joint has two entries of q,
 * (cos θ, sin θ), and one of v; pin_q_from_angles makes q from one angle (or
 * displacement) per joint in the order of v, outside any timed call. Every
 * matrix is written row-major.
 *
 * The compute calls run exactly one Pinocchio algorithm on the handle's Data,
 * with the inputs passed to Pinocchio as Eigen::Map views of the caller's
 * arrays (no copy in). The result stays in Data; the out pointer, if not NULL,
 * receives a copy of it (so a timed call passes NULL and nothing is copied out).
 *
 * Return values: 0 on success, -1 if Pinocchio threw (the message is then in
 * pin_last_error). Sizes are the caller's responsibility (the Rust wrapper
 * checks them).
 */
#ifndef BENCH_PINOCCHIO_HARNESS_H
#define BENCH_PINOCCHIO_HARNESS_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct pin_handle pin_handle;

/* Loads a URDF. NULL if Pinocchio cannot (a missing or unreadable file, a
 * parse error): the reason, truncated to err_len - 1 bytes, is in err. */
pin_handle *pin_load(const char *urdf_path, char *err, unsigned long err_len);
void pin_free(pin_handle *h);

long pin_nq(const pin_handle *h);
long pin_nv(const pin_handle *h);
long pin_nframes(const pin_handle *h);
/* The index of the frame `name`: a BODY frame (a URDF link) if there is one of
 * that name, else the first frame of any type; -1 if none. */
long pin_frame_id(const pin_handle *h, const char *name);
/* The last exception's message of this handle (empty if none). */
const char *pin_last_error(const pin_handle *h);

/* q (nq) from one angle or displacement per joint (nv, in the order of v): a
 * continuous joint's angle θ becomes (cos θ, sin θ). -1 for a joint with more
 * than one velocity (none in a fixed-base URDF model). */
int pin_q_from_angles(const pin_handle *h, const double *angles, double *q_out);

/* pinocchio::crba(model, data, q) (Convention::LOCAL, the default): the
 * upper triangle of M in data.M. M_out (nv × nv) gets M made symmetric.
 * pin_crba_world: crba(model, data, q, Convention::WORLD). */
int pin_crba(pin_handle *h, const double *q, double *M_out);
int pin_crba_world(pin_handle *h, const double *q, double *M_out);
/* pinocchio::rnea(model, data, q, v, a): τ = M a + C v + g in data.tau. */
int pin_rnea(pin_handle *h, const double *q, const double *v, const double *a, double *tau_out);
/* pinocchio::aba(model, data, q, v, tau) (Convention::LOCAL, the default): data.ddq.
 * pin_aba_world: aba(model, data, q, v, tau, Convention::WORLD). */
int pin_aba(pin_handle *h, const double *q, const double *v, const double *tau, double *a_out);
int pin_aba_world(pin_handle *h, const double *q, const double *v, const double *tau, double *a_out);
/* pinocchio::computeGeneralizedGravity(model, data, q): data.g. */
int pin_gravity(pin_handle *h, const double *q, double *g_out);
/* pinocchio::computeFrameJacobian(model, data, q, frame_id, LOCAL, J): from q
 * alone, the forward kinematics of the frame's supporting joints and their
 * Jacobian columns, expressed in the frame (linear rows first). J is the
 * handle's 6 × nv matrix, zeroed when it is allocated (columns of joints that
 * do not support the frame stay zero, as Pinocchio requires). J_out (6 × nv)
 * gets a copy. */
int pin_frame_jacobian(pin_handle *h, const double *q, long frame_id, double *J_out);

#ifdef __cplusplus
}
#endif

#endif
