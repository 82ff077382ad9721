#pragma once
/// \file table_summary.hpp
/// The derived quantities a lab engineer checks first for a table (`shaketraj describe`).

#include <array>
#include <complex>
#include <string>
#include <vector>

#include "shaketraj/models/linearization.hpp"
#include "shaketraj/models/table_params.hpp"

namespace shaketraj {

/// A lightly damped pair of eigenvalues (or zeros) as a frequency and a damping ratio.
struct ModalFrequency {
  double hz = 0;       ///< |lambda| / (2 pi) [Hz]
  double damping = 0;  ///< -Re(lambda) / |lambda| [-]
};

/// Capacities and modal data of a table.
struct TableSummary {
  double oil_column_hz = 0;                           ///< oil-column natural frequency at mid-stroke [Hz]
  double oil_column_damping = 0;                      ///< its damping ratio [-]
  std::array<std::complex<double>, 4> eigenvalues{};  ///< eq. 11 linearisation [1/s]
  double no_load_flow = 0;                            ///< flow at full opening with no load [m^3/s]
  double no_load_velocity = 0;                        ///< table speed at that flow [m/s]
  double force_capacity = 0;                          ///< Ap (Ps - Pr) [N]
  double max_bare_acceleration = 0;                   ///< force capacity / Mt [m/s^2]
  double stroke = 0;                                  ///< total stroke 2 x0 [m]
  double valve_gain = 0;                              ///< e of eq. 11: dP1'/du at mid-stroke [Pa/(m s)]
  double laminar_slope = 0;                           ///< c of eq. 11 [1/s]
  /// The whole test system's mid-stroke linearisation (linearizeTestSystem: the table, the
  /// spool lag if any, the specimen's modes): its eigenvalues [1/s], largest imaginary part
  /// first, each complex pair once (positive imaginary part).
  std::vector<std::complex<double>> coupled_eigenvalues;
  /// Its oscillatory modes (the coupled oil column and specimen modes), lowest first.
  std::vector<ModalFrequency> coupled_modes;
  /// The frequencies where the table's acceleration response to the spool dips: the
  /// oscillatory zeros of the transfer function from the spool (its command, with a lag) to
  /// the table's acceleration, lowest first (with a specimen, near its fixed-base modes: its
  /// anti-resonances).
  std::vector<ModalFrequency> anti_resonances;
  double total_moving_mass = 0;  ///< Mt plus the specimen's modal masses [kg]
};

/// Computes the summary of a table (the parameters must be valid).
TableSummary summarizeTable(const TableParams& p);

/// Human-readable report: parameters and derived quantities.
std::string formatTableSummary(const TableParams& p, const TableSummary& s, const std::string& name = {},
                               const std::string& specimen_name = {});

}  // namespace shaketraj
