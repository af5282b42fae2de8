/*
 * The six FMI functions the kernel calls, declared from the signatures of the FMI 2.0
 * (fmi2FunctionTypes.h, fmi2TypesPlatform.h) and FMI 3.0 (fmi3FunctionTypes.h,
 * fmi3PlatformTypes.h) standards, so that the kernel compiles without the FMI headers (at
 * `pip install` time nothing else is available). tests/test_kernel.py compiles these
 * declarations against the official headers fmpy ships and fails if a type differs.
 *
 * fmi2Status and fmi3Status are enums (OK = 0, Warning, Discard, Error, Fatal, [Pending]);
 * an enum is returned like an int on every C ABI, so the kernel reads them as int. The test
 * defines VK_FMI2_STATUS / VK_FMI3_STATUS as the standard's enums to check the rest exactly.
 */
#ifndef VK_FMI_H
#define VK_FMI_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifndef VK_FMI2_STATUS
#define VK_FMI2_STATUS int
#endif
#ifndef VK_FMI3_STATUS
#define VK_FMI3_STATUS int
#endif

/* FMI 2.0: fmi2Component = void*, fmi2ValueReference = unsigned int, fmi2Real = double,
   fmi2Boolean = int */
typedef VK_FMI2_STATUS vk_fmi2_set_real(void *c, const unsigned int vr[], size_t nvr,
                                        const double value[]);
typedef VK_FMI2_STATUS vk_fmi2_get_real(void *c, const unsigned int vr[], size_t nvr,
                                        double value[]);
typedef VK_FMI2_STATUS vk_fmi2_do_step(void *c, double currentCommunicationPoint,
                                       double communicationStepSize,
                                       int noSetFMUStatePriorToCurrentPoint);

/* FMI 3.0: fmi3Instance = void*, fmi3ValueReference = uint32_t, fmi3Float64 = double,
   fmi3Boolean = bool */
typedef VK_FMI3_STATUS vk_fmi3_set_float64(void *instance, const uint32_t valueReferences[],
                                           size_t nValueReferences, const double values[],
                                           size_t nValues);
typedef VK_FMI3_STATUS vk_fmi3_get_float64(void *instance, const uint32_t valueReferences[],
                                           size_t nValueReferences, double values[],
                                           size_t nValues);
typedef VK_FMI3_STATUS vk_fmi3_do_step(void *instance, double currentCommunicationPoint,
                                       double communicationStepSize,
                                       bool noSetFMUStatePriorToCurrentPoint,
                                       bool *eventHandlingNeeded, bool *terminateSimulation,
                                       bool *earlyReturn, double *lastSuccessfulTime);

#endif
