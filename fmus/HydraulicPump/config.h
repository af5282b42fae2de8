/* HydraulicPump: generated layout (value references, ModelData); see README.md. */
#ifndef HYDRAULICPUMP_CONFIG_H
#define HYDRAULICPUMP_CONFIG_H

#define MODEL_IDENTIFIER HydraulicPump
#define INSTANTIATION_TOKEN "{a80b29a5-ef1e-4df0-b2af-fd8d68c30781}"
/* setFloat64 stores the inputs through vibInput; doStep changes nothing (algebraic)
   (component.h) */
#define VIB_SET_TRACKS_CHANGES 1
#define VIB_STEP_KEEPS_VALUES 1
/* value references 1..18 are ModelData's first 18 doubles, read by the framework */
#define VIB_VR_IS_INDEX 18
#define VIB_VR_LAST_FIELD omega_min

/* value references: EXPLICIT numbers, identical in FMI2.xml and FMI3.xml (0 = time) */
typedef enum {
    vr_Q_demand = 1, /* input [m3/s] */
    vr_omega = 2, /* input [rad/s] */
    vr_p_sys = 3, /* output [Pa] */
    vr_P_hyd = 4, /* output [W] */
    vr_P_shaft = 5, /* output [W] */
    vr_tau_shaft = 6, /* output [N.m] */
    vr_P_loss = 7, /* output [W] */
    vr_Q_case = 8, /* output [m3/s] */
    vr_stroke = 9, /* output [1] */
    vr_eta_pump = 10, /* output [1] */
    vr_p_nom = 11, /* parameter [Pa] */
    vr_dp_droop = 12, /* parameter [Pa] */
    vr_Q_rated = 13, /* parameter [m3/s] */
    vr_D_max = 14, /* parameter [m3/rad] */
    vr_Q_case_nom = 15, /* parameter [m3/s] */
    vr_eta_mech = 16, /* parameter [1] */
    vr_tau_drag = 17, /* parameter [N.m] */
    vr_omega_min = 18 /* parameter [rad/s] */
} ValueReference;

typedef struct {
    double Q_demand; /* input [m3/s] */
    double omega; /* input [rad/s] */
    double p_sys; /* output [Pa] */
    double P_hyd; /* output [W] */
    double P_shaft; /* output [W] */
    double tau_shaft; /* output [N.m] */
    double P_loss; /* output [W] */
    double Q_case; /* output [m3/s] */
    double stroke; /* output [1] */
    double eta_pump; /* output [1] */
    double p_nom; /* parameter [Pa] */
    double dp_droop; /* parameter [Pa] */
    double Q_rated; /* parameter [m3/s] */
    double D_max; /* parameter [m3/rad] */
    double Q_case_nom; /* parameter [m3/s] */
    double eta_mech; /* parameter [1] */
    double tau_drag; /* parameter [N.m] */
    double omega_min; /* parameter [rad/s] */
} ModelData;

/* variable name of a value reference, for error messages */
static inline const char *vrName(ValueReference vr) {
    switch (vr) {
        case vr_Q_demand: return "Q_demand";
        case vr_omega: return "omega";
        case vr_p_sys: return "p_sys";
        case vr_P_hyd: return "P_hyd";
        case vr_P_shaft: return "P_shaft";
        case vr_tau_shaft: return "tau_shaft";
        case vr_P_loss: return "P_loss";
        case vr_Q_case: return "Q_case";
        case vr_stroke: return "stroke";
        case vr_eta_pump: return "eta_pump";
        case vr_p_nom: return "p_nom";
        case vr_dp_droop: return "dp_droop";
        case vr_Q_rated: return "Q_rated";
        case vr_D_max: return "D_max";
        case vr_Q_case_nom: return "Q_case_nom";
        case vr_eta_mech: return "eta_mech";
        case vr_tau_drag: return "tau_drag";
        case vr_omega_min: return "omega_min";
    }
    return "(unknown)";
}

/* unit of a value reference, for error messages */
static inline const char *vrUnit(ValueReference vr) {
    switch (vr) {
        case vr_Q_demand: return "m3/s";
        case vr_omega: return "rad/s";
        case vr_p_sys: return "Pa";
        case vr_P_hyd: return "W";
        case vr_P_shaft: return "W";
        case vr_tau_shaft: return "N.m";
        case vr_P_loss: return "W";
        case vr_Q_case: return "m3/s";
        case vr_stroke: return "1";
        case vr_eta_pump: return "1";
        case vr_p_nom: return "Pa";
        case vr_dp_droop: return "Pa";
        case vr_Q_rated: return "m3/s";
        case vr_D_max: return "m3/rad";
        case vr_Q_case_nom: return "m3/s";
        case vr_eta_mech: return "1";
        case vr_tau_drag: return "N.m";
        case vr_omega_min: return "rad/s";
    }
    return "";
}

/* inputs stored by the framework (their setFloat64 case is vibInput on the field) */
#define VIB_PLAIN_INPUT(vr) ((vr) == vr_Q_demand || (vr) == vr_omega)

#endif /* HYDRAULICPUMP_CONFIG_H */
