# Motor, amplifier and sensor catalogue of the MIT direct-drive arm (thesis Table 7-I, §7.2-7.5,
# App. B). Values marked "seed" are printed in the thesis; "chosen" values are not given there and
# are documented in docs/ARM_MODEL.md with the reason for each choice. Derived quantities
# (torque constant, phase resistance, inductance, amplifier gains, thermal resistance) are
# computed in ddarm_description/motors.py from these entries, never stored twice.

motors:
  bl35:
    description: 35 cm rare-earth brushless DC motor (Table 7-I, first row)
    diameter_m: 0.35                    # seed
    peak_torque_nm: 660.0               # seed
    rotor_inertia_kg_m2: 0.181          # seed
    poles: 30                           # seed (15 pole pairs)
    instantaneous_current_a: 50.0       # seed, peak phase-current amplitude
    continuous_current_a: 15.0          # seed
    mass_kg: 20.39                      # seed
    motor_constant_nm_per_sqrt_w: 7.5   # seed, rated
    rotor_mass_kg: 6.0                  # chosen: ~30 % of the motor mass
    axial_length_m: 0.10                # chosen
    stator_slots: 60                    # chosen: integral slot (2 per pole), slot ripple at 60/rev
    brake_holding_torque_nm: 198.0      # chosen: the continuous torque (kt x continuous current)
    reluctance_torque_nm_per_a2: 0.0    # chosen: none (a well-adjusted commutation; motors.py)
    torque_ripple:                      # chosen: Kt(theta) = Kt0 (1 + sum a cos(n theta + phi))
      - {per_revolution: 30, amplitude: 0.035, phase_rad: 0.4}   # pole ripple
      - {per_revolution: 60, amplitude: 0.025, phase_rad: 1.1}   # slot ripple
    thermal:
      time_constant_s: 1200.0           # chosen: winding-to-ambient, one-node model
      ambient_c: 25.0
      insulation_limit_c: 155.0         # chosen: class F; continuous current reaches it at ambient
      derate_start_c: 130.0             # chosen: current limit ramps to zero between this and the fault
      fault_c: 155.0
      resistance_tempco_per_k: 0.00393  # copper

  bl25:
    description: 25 cm rare-earth brushless DC motor (Table 7-I, second row)
    diameter_m: 0.25                    # seed
    peak_torque_nm: 230.0               # seed
    rotor_inertia_kg_m2: 0.0256         # seed
    poles: 18                           # seed (9 pole pairs, matches App. B)
    instantaneous_current_a: 30.0       # seed
    continuous_current_a: 10.0          # seed
    mass_kg: 16.5                       # seed
    motor_constant_nm_per_sqrt_w: 2.5   # seed, rated (2.366 measured, §2.3.2)
    rotor_mass_kg: 4.0                  # chosen
    axial_length_m: 0.09                # chosen
    stator_slots: 36                    # chosen: 2 slots per pole, slot ripple at 36/rev
    brake_holding_torque_nm: 76.7       # chosen: the continuous torque
    reluctance_torque_nm_per_a2: 0.0    # chosen: none (a well-adjusted commutation; motors.py)
    torque_ripple:
      - {per_revolution: 18, amplitude: 0.04, phase_rad: 0.3}    # pole ripple
      - {per_revolution: 36, amplitude: 0.03, phase_rad: 1.7}    # slot ripple
    thermal:
      time_constant_s: 900.0
      ambient_c: 25.0
      insulation_limit_c: 155.0
      derate_start_c: 130.0
      fault_c: 155.0
      resistance_tempco_per_k: 0.00393

# PWM current-loop amplifier of fig. 7-3, one per joint. The fig. 7-3 loop has no integrator:
# V_m = k_a (k1 dV - K_i i). Poles at no load (rotor only) are placed where the thesis measured
# them; inductance and loop gain follow (motors.py).
amplifier:
  bus_voltage_v: 340.0                  # seed, §7.2.3
  pwm_frequency_hz: 2000.0              # seed
  no_load_poles_hz: [3.65, 68.0]        # seed, §7.3.1 (measured on the 25 cm motor)
  dc_gain_db: 35.0                      # seed; read as tach volts per command volt (SOURCES §3B-12)
  command_full_scale_v: 10.0            # chosen: D/A +-10 V

sensors:
  resolver_bits: 16                     # seed
  commutation_bits: 10                  # seed (R/D word to the commutation ROMs)
  tach_gain_v_per_rad_s: 2.2            # seed
  tach_ripple_fraction: 0.008           # seed says < 1 %
  tach_noise_v_rms: 0.002               # chosen
  tach_ripple_per_revolution: 41        # chosen: commutator segments of the pancake DC tach
  shunt_ohm: 0.01                       # seed, §7.5.1
  isolation_gain_v_per_v: 30.0          # chosen: 30 A through 0.01 ohm -> 9 V, inside the ADC range
  isolation_offsets_v: [-0.135, -0.179, -0.193]   # seed, App. B (phases A, B, C)
  isolation_gain_errors: [0.012, -0.008, 0.005]   # chosen: per-phase relative gain error
  isolation_deadband_v: 0.02            # chosen: near-zero nonlinearity scale (§7.5.1)
  current_noise_v_rms: 0.004            # chosen, at the ADC input
  adc_bits: 12                          # seed
  adc_counts_per_v: 204.8               # seed, App. B
  adc_zero_count: 2048                  # seed, App. B
  adc_channels: [0, 2, 10]              # seed, App. B (phases A, B, C)
  dac_bits: 12                          # seed
  dac_limit_counts: 2047                # seed, App. C
