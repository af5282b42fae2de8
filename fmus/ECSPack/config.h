/* ECSPack: generated layout (value references, ModelData); see README.md. */
#ifndef ECSPACK_CONFIG_H
#define ECSPACK_CONFIG_H

#define MODEL_IDENTIFIER ECSPack
#define INSTANTIATION_TOKEN "{25eea692-e5ea-4aa4-8cff-dea10a78a737}"
/* setFloat64 stores the inputs through vibInput; doStep changes nothing (algebraic)
   (component.h) */
#define VIB_SET_TRACKS_CHANGES 1
#define VIB_STEP_KEEPS_VALUES 1
/* value references 1..11 are ModelData's first 11 doubles, read by the framework */
#define VIB_VR_IS_INDEX 11
#define VIB_VR_LAST_FIELD T_amb

/* value references: EXPLICIT numbers, identical in FMI2.xml and FMI3.xml (0 = time) */
typedef enum {
    vr_mdot_demand = 1, /* input [kg/s] */
    vr_mdot_bleed = 2, /* output [kg/s] */
    vr_P_pneu = 3, /* output [W] */
    vr_mdot_trim = 4, /* output [kg/s] */
    vr_flow_factor = 5, /* parameter [1] */
    vr_trim_fraction = 6, /* parameter [1] */
    vr_cp_air = 7, /* parameter [J/(kg.K)] */
    vr_T_bleed = 8, /* parameter [K] */
    vr_dT_isa = 9, /* parameter [K] */
    vr_altitude = 10, /* input [m] */
    vr_T_amb = 11 /* output [K] */
} ValueReference;

typedef struct {
    double mdot_demand; /* input [kg/s] */
    double mdot_bleed; /* output [kg/s] */
    double P_pneu; /* output [W] */
    double mdot_trim; /* output [kg/s] */
    double flow_factor; /* parameter [1] */
    double trim_fraction; /* parameter [1] */
    double cp_air; /* parameter [J/(kg.K)] */
    double T_bleed; /* parameter [K] */
    double dT_isa; /* parameter [K] */
    double altitude; /* input [m] */
    double T_amb; /* output [K] */
} ModelData;

/* variable name of a value reference, for error messages */
static inline const char *vrName(ValueReference vr) {
    switch (vr) {
        case vr_mdot_demand: return "mdot_demand";
        case vr_mdot_bleed: return "mdot_bleed";
        case vr_P_pneu: return "P_pneu";
        case vr_mdot_trim: return "mdot_trim";
        case vr_flow_factor: return "flow_factor";
        case vr_trim_fraction: return "trim_fraction";
        case vr_cp_air: return "cp_air";
        case vr_T_bleed: return "T_bleed";
        case vr_dT_isa: return "dT_isa";
        case vr_altitude: return "altitude";
        case vr_T_amb: return "T_amb";
    }
    return "(unknown)";
}

/* unit of a value reference, for error messages */
static inline const char *vrUnit(ValueReference vr) {
    switch (vr) {
        case vr_mdot_demand: return "kg/s";
        case vr_mdot_bleed: return "kg/s";
        case vr_P_pneu: return "W";
        case vr_mdot_trim: return "kg/s";
        case vr_flow_factor: return "1";
        case vr_trim_fraction: return "1";
        case vr_cp_air: return "J/(kg.K)";
        case vr_T_bleed: return "K";
        case vr_dT_isa: return "K";
        case vr_altitude: return "m";
        case vr_T_amb: return "K";
    }
    return "";
}

/* inputs stored by the framework (their setFloat64 case is vibInput on the field) */
#define VIB_PLAIN_INPUT(vr) ((vr) == vr_mdot_demand || (vr) == vr_altitude)

#endif /* ECSPACK_CONFIG_H */
