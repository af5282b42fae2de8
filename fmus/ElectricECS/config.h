/* ElectricECS: generated layout (value references, ModelData); see README.md. */
#ifndef ELECTRICECS_CONFIG_H
#define ELECTRICECS_CONFIG_H

#define MODEL_IDENTIFIER ElectricECS
#define INSTANTIATION_TOKEN "{ca3279b0-509e-48ec-a321-0bbe44f517df}"
/* value references 1..25 are ModelData's first 25 doubles, read by the framework */
#define VIB_VR_IS_INDEX 25
#define VIB_VR_LAST_FIELD exit_recovery

/* value references: EXPLICIT numbers, identical in FMI2.xml and FMI3.xml (0 = time) */
typedef enum {
    vr_mdot_demand = 1, /* input [kg/s] */
    vr_altitude = 2, /* input [m] */
    vr_mach = 3, /* input [1] */
    vr_V_bus = 4, /* input [V] */
    vr_P_el = 5, /* output [W] */
    vr_I_bus = 6, /* output [A] */
    vr_P_comp = 7, /* output [W] */
    vr_pressure_ratio = 8, /* output [1] */
    vr_p_amb = 9, /* output [Pa] */
    vr_T_amb = 10, /* output [K] */
    vr_p_in = 11, /* output [Pa] */
    vr_T_in = 12, /* output [K] */
    vr_p_out = 13, /* output [Pa] */
    vr_T_out = 14, /* output [K] */
    vr_eta_c = 15, /* parameter [1] */
    vr_eta_motor = 16, /* parameter [1] */
    vr_eta_inv = 17, /* parameter [1] */
    vr_ram_recovery = 18, /* parameter [1] */
    vr_p_cabin_min = 19, /* parameter [Pa] */
    vr_dp_pack = 20, /* parameter [Pa] */
    vr_cp_air = 21, /* parameter [J/(kg.K)] */
    vr_gamma = 22, /* parameter [1] */
    vr_V_min = 23, /* parameter [V] */
    vr_D_ram = 24, /* output [N] */
    vr_exit_recovery = 25 /* parameter [1] */
} ValueReference;

typedef struct {
    double mdot_demand; /* input [kg/s] */
    double altitude; /* input [m] */
    double mach; /* input [1] */
    double V_bus; /* input [V] */
    double P_el; /* output [W] */
    double I_bus; /* output [A] */
    double P_comp; /* output [W] */
    double pressure_ratio; /* output [1] */
    double p_amb; /* output [Pa] */
    double T_amb; /* output [K] */
    double p_in; /* output [Pa] */
    double T_in; /* output [K] */
    double p_out; /* output [Pa] */
    double T_out; /* output [K] */
    double eta_c; /* parameter [1] */
    double eta_motor; /* parameter [1] */
    double eta_inv; /* parameter [1] */
    double ram_recovery; /* parameter [1] */
    double p_cabin_min; /* parameter [Pa] */
    double dp_pack; /* parameter [Pa] */
    double cp_air; /* parameter [J/(kg.K)] */
    double gamma; /* parameter [1] */
    double V_min; /* parameter [V] */
    double D_ram; /* output [N] */
    double exit_recovery; /* parameter [1] */
} ModelData;

/* variable name of a value reference, for error messages */
static inline const char *vrName(ValueReference vr) {
    switch (vr) {
        case vr_mdot_demand: return "mdot_demand";
        case vr_altitude: return "altitude";
        case vr_mach: return "mach";
        case vr_V_bus: return "V_bus";
        case vr_P_el: return "P_el";
        case vr_I_bus: return "I_bus";
        case vr_P_comp: return "P_comp";
        case vr_pressure_ratio: return "pressure_ratio";
        case vr_p_amb: return "p_amb";
        case vr_T_amb: return "T_amb";
        case vr_p_in: return "p_in";
        case vr_T_in: return "T_in";
        case vr_p_out: return "p_out";
        case vr_T_out: return "T_out";
        case vr_eta_c: return "eta_c";
        case vr_eta_motor: return "eta_motor";
        case vr_eta_inv: return "eta_inv";
        case vr_ram_recovery: return "ram_recovery";
        case vr_p_cabin_min: return "p_cabin_min";
        case vr_dp_pack: return "dp_pack";
        case vr_cp_air: return "cp_air";
        case vr_gamma: return "gamma";
        case vr_V_min: return "V_min";
        case vr_D_ram: return "D_ram";
        case vr_exit_recovery: return "exit_recovery";
    }
    return "(unknown)";
}

/* unit of a value reference, for error messages */
static inline const char *vrUnit(ValueReference vr) {
    switch (vr) {
        case vr_mdot_demand: return "kg/s";
        case vr_altitude: return "m";
        case vr_mach: return "1";
        case vr_V_bus: return "V";
        case vr_P_el: return "W";
        case vr_I_bus: return "A";
        case vr_P_comp: return "W";
        case vr_pressure_ratio: return "1";
        case vr_p_amb: return "Pa";
        case vr_T_amb: return "K";
        case vr_p_in: return "Pa";
        case vr_T_in: return "K";
        case vr_p_out: return "Pa";
        case vr_T_out: return "K";
        case vr_eta_c: return "1";
        case vr_eta_motor: return "1";
        case vr_eta_inv: return "1";
        case vr_ram_recovery: return "1";
        case vr_p_cabin_min: return "Pa";
        case vr_dp_pack: return "Pa";
        case vr_cp_air: return "J/(kg.K)";
        case vr_gamma: return "1";
        case vr_V_min: return "V";
        case vr_D_ram: return "N";
        case vr_exit_recovery: return "1";
    }
    return "";
}

#endif /* ELECTRICECS_CONFIG_H */
