/* HydraulicActuator: generated layout (value references, ModelData); see README.md. */
#ifndef HYDRAULICACTUATOR_CONFIG_H
#define HYDRAULICACTUATOR_CONFIG_H

#define MODEL_IDENTIFIER HydraulicActuator
#define INSTANTIATION_TOKEN "{6261c5fb-afe4-48cb-a05b-759e8d286aa7}"
/* setFloat64 stores the inputs through vibInput; doStep changes nothing (algebraic)
   (component.h) */
#define VIB_SET_TRACKS_CHANGES 1
#define VIB_STEP_KEEPS_VALUES 1
/* value references 1..23 are ModelData's first 23 doubles, read by the framework */
#define VIB_VR_IS_INDEX 23
#define VIB_VR_LAST_FIELD phi_max

/* value references: EXPLICIT numbers, identical in FMI2.xml and FMI3.xml (0 = time) */
typedef enum {
    vr_phi = 1, /* input [rad] */
    vr_phi_dot = 2, /* input [rad/s] */
    vr_phi_ddot = 3, /* input [rad/s2] */
    vr_tau_load = 4, /* input [N.m] */
    vr_p_sys = 5, /* input [Pa] */
    vr_Q = 6, /* output [m3/s] */
    vr_P_hyd = 7, /* output [W] */
    vr_F_rod = 8, /* output [N] */
    vr_v_rod = 9, /* output [m/s] */
    vr_x_rod = 10, /* output [m] */
    vr_a_rod = 11, /* output [m/s2] */
    vr_F_piston = 12, /* output [N] */
    vr_dp_load = 13, /* output [Pa] */
    vr_P_mech = 14, /* output [W] */
    vr_Q_leak = 15, /* output [m3/s] */
    vr_r_arm = 16, /* parameter [m] */
    vr_A_piston = 17, /* parameter [m2] */
    vr_Q_leak_nom = 18, /* parameter [m3/s] */
    vr_p_nom = 19, /* parameter [Pa] */
    vr_m_rod = 20, /* parameter [kg] */
    vr_J_surface = 21, /* parameter [kg.m2] */
    vr_phi_0 = 22, /* parameter [rad] */
    vr_phi_max = 23 /* parameter [rad] */
} ValueReference;

typedef struct {
    double phi; /* input [rad] */
    double phi_dot; /* input [rad/s] */
    double phi_ddot; /* input [rad/s2] */
    double tau_load; /* input [N.m] */
    double p_sys; /* input [Pa] */
    double Q; /* output [m3/s] */
    double P_hyd; /* output [W] */
    double F_rod; /* output [N] */
    double v_rod; /* output [m/s] */
    double x_rod; /* output [m] */
    double a_rod; /* output [m/s2] */
    double F_piston; /* output [N] */
    double dp_load; /* output [Pa] */
    double P_mech; /* output [W] */
    double Q_leak; /* output [m3/s] */
    double r_arm; /* parameter [m] */
    double A_piston; /* parameter [m2] */
    double Q_leak_nom; /* parameter [m3/s] */
    double p_nom; /* parameter [Pa] */
    double m_rod; /* parameter [kg] */
    double J_surface; /* parameter [kg.m2] */
    double phi_0; /* parameter [rad] */
    double phi_max; /* parameter [rad] */
    /* not a variable: nonzero when an input or parameter other than p_sys has been set since
       calculateValues last computed the kinematics and forces (inside an algebraic loop it is
       called again and again with only p_sys changed) */
    int kinematics_stale;
} ModelData;

/* variable name of a value reference, for error messages */
static inline const char *vrName(ValueReference vr) {
    switch (vr) {
        case vr_phi: return "phi";
        case vr_phi_dot: return "phi_dot";
        case vr_phi_ddot: return "phi_ddot";
        case vr_tau_load: return "tau_load";
        case vr_p_sys: return "p_sys";
        case vr_Q: return "Q";
        case vr_P_hyd: return "P_hyd";
        case vr_F_rod: return "F_rod";
        case vr_v_rod: return "v_rod";
        case vr_x_rod: return "x_rod";
        case vr_a_rod: return "a_rod";
        case vr_F_piston: return "F_piston";
        case vr_dp_load: return "dp_load";
        case vr_P_mech: return "P_mech";
        case vr_Q_leak: return "Q_leak";
        case vr_r_arm: return "r_arm";
        case vr_A_piston: return "A_piston";
        case vr_Q_leak_nom: return "Q_leak_nom";
        case vr_p_nom: return "p_nom";
        case vr_m_rod: return "m_rod";
        case vr_J_surface: return "J_surface";
        case vr_phi_0: return "phi_0";
        case vr_phi_max: return "phi_max";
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
        case vr_p_sys: return "Pa";
        case vr_Q: return "m3/s";
        case vr_P_hyd: return "W";
        case vr_F_rod: return "N";
        case vr_v_rod: return "m/s";
        case vr_x_rod: return "m";
        case vr_a_rod: return "m/s2";
        case vr_F_piston: return "N";
        case vr_dp_load: return "Pa";
        case vr_P_mech: return "W";
        case vr_Q_leak: return "m3/s";
        case vr_r_arm: return "m";
        case vr_A_piston: return "m2";
        case vr_Q_leak_nom: return "m3/s";
        case vr_p_nom: return "Pa";
        case vr_m_rod: return "kg";
        case vr_J_surface: return "kg.m2";
        case vr_phi_0: return "rad";
        case vr_phi_max: return "rad";
    }
    return "";
}

/* inputs stored by the framework (their setFloat64 case is vibInput on the field, and for
   the kinematic ones, phi .. tau_load, kinematics_stale = 1 when the bits changed) */
#define VIB_PLAIN_INPUT(vr) ((vr) >= vr_phi && (vr) <= vr_p_sys)
#define VIB_INPUT_CHANGED(vr)              \
    do {                                   \
        if ((vr) != vr_p_sys) {            \
            M(kinematics_stale) = 1;       \
        }                                  \
    } while (0)

#endif /* HYDRAULICACTUATOR_CONFIG_H */
