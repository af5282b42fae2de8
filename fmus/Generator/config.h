/* Generator: 270 V DC generator with GCU, voltage droop and a P0 + k P^2 loss model. */
#ifndef GENERATOR_CONFIG_H
#define GENERATOR_CONFIG_H

#define MODEL_IDENTIFIER Generator
#define INSTANTIATION_TOKEN "{ecd8d3cb-3811-4d95-a739-3d305014e483}"
/* setFloat64 stores the inputs through vibInput; doStep changes nothing (algebraic)
   (component.h) */
#define VIB_SET_TRACKS_CHANGES 1
#define VIB_STEP_KEEPS_VALUES 1
/* value references 1..12 are ModelData's first 12 doubles, read by the framework */
#define VIB_VR_IS_INDEX 12
#define VIB_VR_LAST_FIELD omega_min

typedef enum {
    vr_I_load = 1,
    vr_omega = 2,
    vr_V_bus = 3,
    vr_P_el = 4,
    vr_P_loss = 5,
    vr_P_shaft = 6,
    vr_tau_shaft = 7,
    vr_V_ref = 8,
    vr_R_source = 9,
    vr_P_0 = 10,
    vr_k_loss = 11,
    vr_omega_min = 12
} ValueReference;

typedef struct {
    /* inputs */
    double I_load; /* A, sum of the consumer currents (< 0: power fed back into the bus) */
    double omega;  /* rad/s, generator shaft speed */
    /* outputs */
    double V_bus;     /* V */
    double P_el;      /* W, electrical power delivered to the bus */
    double P_loss;    /* W */
    double P_shaft;   /* W, mechanical power taken from the drive shaft */
    double tau_shaft; /* N.m */
    /* parameters */
    double V_ref;     /* V */
    double R_source;  /* Ohm */
    double P_0;       /* W */
    double k_loss;    /* 1/W */
    double omega_min; /* rad/s */
} ModelData;

/* inputs stored by the framework (their setFloat64 case is vibInput on the field) */
#define VIB_PLAIN_INPUT(vr) ((vr) == vr_I_load || (vr) == vr_omega)

#endif /* GENERATOR_CONFIG_H */
