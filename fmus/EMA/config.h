/* EMA: generated layout (value references, ModelData); see README.md. */
#ifndef EMA_CONFIG_H
#define EMA_CONFIG_H

#define MODEL_IDENTIFIER EMA
#define INSTANTIATION_TOKEN "{306a0a98-30ea-41fe-ba5d-8bffc9ba7e2c}"
/* no VIB_VR_IS_INDEX: tests/vendor_fmus.py builds a copy whose getters convert units */

/* value references: EXPLICIT numbers, identical in FMI2.xml and FMI3.xml (0 = time) */
typedef enum {
    vr_phi = 1, /* input [rad] */
    vr_phi_dot = 2, /* input [rad/s] */
    vr_phi_ddot = 3, /* input [rad/s2] */
    vr_tau_load = 4, /* input [N.m] */
    vr_V_bus = 5, /* input [V] */
    vr_I_bus = 6, /* output [A] */
    vr_I_motor = 7, /* output [A] */
    vr_P_el = 8, /* output [W] */
    vr_omega_motor = 9, /* output [rad/s] */
    vr_tau_motor = 10, /* output [N.m] */
    vr_P_mech = 11, /* output [W] */
    vr_P_loss = 12, /* output [W] */
    vr_V_motor = 13, /* output [V] */
    vr_P_kinetic_motor = 14, /* output [W] */
    vr_P_dissipated = 15, /* output [W] */
    vr_P_copper = 16, /* output [W] */
    vr_P_gear_loss = 17, /* output [W] */
    vr_P_inverter_loss = 18, /* output [W] */
    vr_P_brake = 19, /* output [W] */
    vr_gear_mode = 20, /* output [1] */
    vr_N = 21, /* parameter [1] */
    vr_J_motor = 22, /* parameter [kg.m2] */
    vr_J_surface = 23, /* parameter [kg.m2] */
    vr_eta_fwd = 24, /* parameter [1] */
    vr_eta_back = 25, /* parameter [1] */
    vr_K_t = 26, /* parameter [N.m/A] */
    vr_R_phase = 27, /* parameter [Ohm] */
    vr_eta_inv = 28, /* parameter [1] */
    vr_P_idle = 29, /* parameter [W] */
    vr_regen = 30, /* parameter [1] */
    vr_V_min = 31 /* parameter [V] */
} ValueReference;

typedef struct {
    double phi; /* input [rad] */
    double phi_dot; /* input [rad/s] */
    double phi_ddot; /* input [rad/s2] */
    double tau_load; /* input [N.m] */
    double V_bus; /* input [V] */
    double I_bus; /* output [A] */
    double I_motor; /* output [A] */
    double P_el; /* output [W] */
    double omega_motor; /* output [rad/s] */
    double tau_motor; /* output [N.m] */
    double P_mech; /* output [W] */
    double P_loss; /* output [W] */
    double V_motor; /* output [V] */
    double P_kinetic_motor; /* output [W] */
    double P_dissipated; /* output [W] */
    double P_copper; /* output [W] */
    double P_gear_loss; /* output [W] */
    double P_inverter_loss; /* output [W] */
    double P_brake; /* output [W] */
    double gear_mode; /* output [1] */
    double N; /* parameter [1] */
    double J_motor; /* parameter [kg.m2] */
    double J_surface; /* parameter [kg.m2] */
    double eta_fwd; /* parameter [1] */
    double eta_back; /* parameter [1] */
    double K_t; /* parameter [N.m/A] */
    double R_phase; /* parameter [Ohm] */
    double eta_inv; /* parameter [1] */
    double P_idle; /* parameter [W] */
    double regen; /* parameter [1] */
    double V_min; /* parameter [V] */
} ModelData;

/* variable name of a value reference, for error messages */
static inline const char *vrName(ValueReference vr) {
    switch (vr) {
        case vr_phi: return "phi";
        case vr_phi_dot: return "phi_dot";
        case vr_phi_ddot: return "phi_ddot";
        case vr_tau_load: return "tau_load";
        case vr_V_bus: return "V_bus";
        case vr_I_bus: return "I_bus";
        case vr_I_motor: return "I_motor";
        case vr_P_el: return "P_el";
        case vr_omega_motor: return "omega_motor";
        case vr_tau_motor: return "tau_motor";
        case vr_P_mech: return "P_mech";
        case vr_P_loss: return "P_loss";
        case vr_V_motor: return "V_motor";
        case vr_P_kinetic_motor: return "P_kinetic_motor";
        case vr_P_dissipated: return "P_dissipated";
        case vr_P_copper: return "P_copper";
        case vr_P_gear_loss: return "P_gear_loss";
        case vr_P_inverter_loss: return "P_inverter_loss";
        case vr_P_brake: return "P_brake";
        case vr_gear_mode: return "gear_mode";
        case vr_N: return "N";
        case vr_J_motor: return "J_motor";
        case vr_J_surface: return "J_surface";
        case vr_eta_fwd: return "eta_fwd";
        case vr_eta_back: return "eta_back";
        case vr_K_t: return "K_t";
        case vr_R_phase: return "R_phase";
        case vr_eta_inv: return "eta_inv";
        case vr_P_idle: return "P_idle";
        case vr_regen: return "regen";
        case vr_V_min: return "V_min";
    }
    return "(unknown)";
}

/* unit of a value reference, for error messages */
static inline const char *vrUnit(ValueReference vr) {
    switch (vr) {
        case vr_phi: return "rad";
        case vr_phi_dot: return "rad/s";
        case vr_phi_ddot: return "rad/s2";
        case vr_tau_load: return "N.m";
        case vr_V_bus: return "V";
        case vr_I_bus: return "A";
        case vr_I_motor: return "A";
        case vr_P_el: return "W";
        case vr_omega_motor: return "rad/s";
        case vr_tau_motor: return "N.m";
        case vr_P_mech: return "W";
        case vr_P_loss: return "W";
        case vr_V_motor: return "V";
        case vr_P_kinetic_motor: return "W";
        case vr_P_dissipated: return "W";
        case vr_P_copper: return "W";
        case vr_P_gear_loss: return "W";
        case vr_P_inverter_loss: return "W";
        case vr_P_brake: return "W";
        case vr_gear_mode: return "1";
        case vr_N: return "1";
        case vr_J_motor: return "kg.m2";
        case vr_J_surface: return "kg.m2";
        case vr_eta_fwd: return "1";
        case vr_eta_back: return "1";
        case vr_K_t: return "N.m/A";
        case vr_R_phase: return "Ohm";
        case vr_eta_inv: return "1";
        case vr_P_idle: return "W";
        case vr_regen: return "1";
        case vr_V_min: return "V";
    }
    return "";
}

#endif /* EMA_CONFIG_H */
