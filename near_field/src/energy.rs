//! Energy bookkeeping of the explicit scheme.
//!
//! `total = kinetic + internal + viscous + contact + dashpot_dissipated -
//! gravity_work`, which the exact dynamics conserves: `internal` is the
//! stress work (stored elastic energy plus what crushing and plastic flow
//! dissipated, and, with `target.inverse_q > 0`, what the intrinsic
//! attenuation dissipated: it is the work of the stress the nodes see,
//! material stress less memory variables), `viscous` the work of the bulk viscosity, `contact` the work
//! absorbed by the contact forces (`-integral f_c . v dt`, trapezoidal in
//! time: the energy stored in the penalty springs plus what slip dissipated,
//! plus the penalty's own hysteresis where its stiffness follows the
//! crushing tangent), `dashpot_dissipated` what the absorbing walls took
//! out, `gravity_work` the work gravity did on the moving masses. Reported
//! beside them, not added: `friction_dissipated` (the part of `contact`
//! lost in slip, from the slip increments), `debris_dissipated` (the part
//! lost in eroded nodes' contacts, by their dashpot or hysteretic
//! unloading, `target.debris_restitution`) and `contact_stored` (the
//! springs' energy now). The drift of `total` from its initial value, over
//! the largest energy in play, is the scheme's energy error: it measures the
//! time integration, not the constitutive models.

/// Accumulated energies, J.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyLedger {
    /// Kinetic energy.
    pub kinetic: f64,
    /// Stress work.
    pub internal: f64,
    /// Bulk-viscosity work.
    pub viscous: f64,
    /// Work absorbed by the contact forces.
    pub contact: f64,
    /// Energy stored in the penalty springs now (part of `contact`).
    pub contact_stored: f64,
    /// Friction dissipated (part of `contact`).
    pub friction_dissipated: f64,
    /// Lost in eroded nodes' contacts, their dashpot or hysteretic
    /// unloading (part of `contact`).
    pub debris_dissipated: f64,
    /// Dissipated by wall dashpots.
    pub dashpot_dissipated: f64,
    /// Work done by gravity.
    pub gravity_work: f64,
}

impl EnergyLedger {
    /// The conserved sum.
    pub fn total(&self) -> f64 {
        self.kinetic + self.internal + self.viscous + self.contact + self.dashpot_dissipated
            - self.gravity_work
    }

    /// Signed relative energy error against the total `e0` at the start:
    /// `(total - e0) / scale` (the stability lines, the blow-up check and the
    /// run's largest error all use it).
    pub fn relative_error(&self, e0: f64) -> f64 {
        (self.total() - e0) / self.scale().max(1e-300)
    }

    /// The largest single term (scale for the relative error).
    pub fn scale(&self) -> f64 {
        [
            self.kinetic,
            self.internal.abs(),
            self.viscous,
            self.contact.abs(),
            self.dashpot_dissipated,
            self.gravity_work.abs(),
        ]
        .into_iter()
        .fold(0.0, f64::max)
    }
}

/// Energy time series (for `/energy` in the run file).
#[derive(Clone, Debug, Default)]
pub struct EnergySeries {
    /// Time, s.
    pub time: Vec<f64>,
    /// Ledgers at those times.
    pub values: Vec<EnergyLedger>,
}
