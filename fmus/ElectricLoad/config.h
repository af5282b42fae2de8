/* ElectricLoad: profile-driven constant-power / constant-impedance electrical load. */
#ifndef ELECTRICLOAD_CONFIG_H
#define ELECTRICLOAD_CONFIG_H

#define MODEL_IDENTIFIER ElectricLoad
#define INSTANTIATION_TOKEN "{0841ee42-2eea-46df-9f48-8b786d4836f7}"
/* setFloat64 stores the inputs through vibInput; doStep changes nothing (algebraic)
   (component.h) */
#define VIB_SET_TRACKS_CHANGES 1
#define VIB_STEP_KEEPS_VALUES 1
/* value references 1..7 are ModelData's first 7 doubles, read by the framework */
#define VIB_VR_IS_INDEX 7
#define VIB_VR_LAST_FIELD V_min

typedef enum {
    vr_P_demand = 1,
    vr_V_bus = 2,
    vr_P_el = 3,
    vr_I_bus = 4,
    vr_V_nom = 5,
    vr_k_Z = 6,
    vr_V_min = 7
} ValueReference;

typedef struct {
    /* inputs */
    double P_demand; /* W, demanded power at nominal voltage (from the profile) */
    double V_bus;    /* V */
    /* outputs */
    double P_el;  /* W, power drawn from the bus */
    double I_bus; /* A, current drawn from the bus */
    /* parameters */
    double V_nom; /* V */
    double k_Z;   /* 1, constant-impedance share */
    double V_min; /* V */
} ModelData;

/* inputs stored by the framework (their setFloat64 case is vibInput on the field) */
#define VIB_PLAIN_INPUT(vr) ((vr) == vr_P_demand || (vr) == vr_V_bus)

#endif /* ELECTRICLOAD_CONFIG_H */
