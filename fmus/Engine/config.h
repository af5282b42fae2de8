/* Engine: fuel-flow delta caused by shaft-power, bleed and ram-drag off-takes along the
 * mission (docs/data.md §5.2, §9.1). */
#ifndef ENGINE_CONFIG_H
#define ENGINE_CONFIG_H

#define MODEL_IDENTIFIER Engine
#define INSTANTIATION_TOKEN "{b2fb0c25-5fa8-49cf-93ea-84ad125d012a}"
/* setFloat64 stores the inputs through vibInput; doStep advances m_fuel_delta only,
   which calculateValues does not read (component.h) */
#define VIB_SET_TRACKS_CHANGES 1
#define VIB_STEP_KEEPS_VALUES 1

typedef enum {
    vr_P_shaft = 1,
    vr_mdot_bleed = 2,
    vr_mdot_fuel_base = 3,
    vr_omega_spool = 4,
    vr_mdot_fuel_delta = 5,
    vr_mdot_fuel = 6,
    vr_fuel_delta_rel = 7,
    vr_omega_out = 8,
    vr_m_fuel_delta = 9,
    vr_tsfc = 10,
    vr_k_P = 11,
    vr_k_B = 12,
    vr_thrust = 13,
    vr_throttle = 14,
    vr_D_ram = 15,
    vr_m_aircraft = 16,
    vr_mdot_fuel_shaft = 17,
    vr_mdot_fuel_bleed = 18,
    vr_mdot_fuel_ram = 19,
    vr_dmdot_dmass = 20,
    vr_tsfc_op = 21,
    vr_idle_weight = 22,
    vr_k_P_idle = 23,
    vr_bleed_hp_factor = 24,
    vr_throttle_idle = 25,
    vr_throttle_approach = 26,
    vr_F_ref = 27
} ValueReference;

typedef struct {
    /* inputs */
    double P_shaft;        /* W, shaft power taken from the accessory gearbox (< 0: returned) */
    double mdot_bleed;     /* kg/s, bleed air extracted */
    double mdot_fuel_base; /* kg/s, baseline fuel flow without off-takes (performance model) */
    double omega_spool;    /* rad/s, HP spool / accessory pad speed */
    double thrust;         /* N, baseline net thrust of this engine (performance model) */
    double throttle;       /* 1, thrust over the maximum available at altitude and Mach */
    double D_ram;          /* N, ram drag of the systems' air inlets charged to this engine */
    double m_aircraft;     /* kg, aircraft mass */
    /* outputs */
    double mdot_fuel_delta; /* kg/s */
    double mdot_fuel;       /* kg/s */
    double fuel_delta_rel;  /* 1 */
    double omega_out;       /* rad/s */
    double mdot_fuel_shaft; /* kg/s */
    double mdot_fuel_bleed; /* kg/s */
    double mdot_fuel_ram;   /* kg/s */
    double dmdot_dmass;     /* 1/s: extra fuel flow per kg of aircraft mass */
    double tsfc_op;         /* kg/(N.s) */
    double idle_weight;     /* 1 */
    /* state (also an output) */
    double m_fuel_delta; /* kg, integral of mdot_fuel_delta */
    /* parameters */
    double tsfc;              /* kg/(N.s), used when thrust or base fuel flow is 0 */
    double k_P;               /* N/W, at and above the approach setting */
    double k_B;               /* N/(kg/s), at thrust F_ref */
    double k_P_idle;          /* N/W, at idle */
    double bleed_hp_factor;   /* 1, HP-port bleed cost over IP-port bleed cost at idle */
    double throttle_idle;     /* 1 */
    double throttle_approach; /* 1 */
    double F_ref;             /* N */
} ModelData;

#endif /* ENGINE_CONFIG_H */
