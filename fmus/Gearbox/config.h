/* Gearbox: accessory gearbox with four pads and a constant efficiency. */
#ifndef GEARBOX_CONFIG_H
#define GEARBOX_CONFIG_H

#define MODEL_IDENTIFIER Gearbox
#define INSTANTIATION_TOKEN "{c7f955e1-cc62-4e9e-ad1b-e1d3d2e84195}"
/* setFloat64 stores the inputs through vibInput; doStep changes nothing (algebraic)
   (component.h) */
#define VIB_SET_TRACKS_CHANGES 1
#define VIB_STEP_KEEPS_VALUES 1

typedef enum {
    vr_omega_in = 1,
    vr_P_1 = 2,
    vr_P_2 = 3,
    vr_P_3 = 4,
    vr_P_4 = 5,
    vr_omega_1 = 6,
    vr_omega_2 = 7,
    vr_omega_3 = 8,
    vr_omega_4 = 9,
    vr_P_offtake = 10,
    vr_P_loss = 11,
    vr_ratio_1 = 12,
    vr_ratio_2 = 13,
    vr_ratio_3 = 14,
    vr_ratio_4 = 15,
    vr_eta = 16
} ValueReference;

#define GEARBOX_PADS 4

typedef struct {
    /* inputs */
    double omega_in;          /* rad/s, engine accessory-pad speed */
    double P[GEARBOX_PADS];   /* W, P_1..P_4: shaft power demanded by the driven machines */
    /* outputs */
    double omega[GEARBOX_PADS]; /* rad/s, omega_1..omega_4 */
    double P_offtake;           /* W, power taken from the engine */
    double P_loss;              /* W */
    /* parameters */
    double ratio[GEARBOX_PADS]; /* 1, ratio_1..ratio_4: pad speed / input speed */
    double eta;                 /* 1, mechanical efficiency */
} ModelData;

#endif /* GEARBOX_CONFIG_H */
