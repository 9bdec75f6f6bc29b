/* The FMI 1.0 and 2.0 loggers are variadic (printf-style), which stable Rust cannot define.
 * These shims format the message and hand it to the Rust side: FMI 2.0's with the
 * componentEnvironment the master passed at instantiation (a pointer to that instance's
 * message sink), FMI 1.0's, whose first argument is the component itself, by instance name.
 * Their signatures are fmi2CallbackLogger of fmi2FunctionTypes.h and fmiCallbackLogger of
 * FMI 1.0's fmiFunctions.h / fmiModelFunctions.h; the Rust declarations are checked against
 * the types they are stored as at compile time (src/import/log.rs). */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

extern void fmi_master_fmi2_log(void *env, const char *instance, int status, const char *category,
                                const char *message);
extern void fmi_master_fmi1_log(const char *instance, int status, const char *category,
                                const char *message);

/* The message with its arguments filled in (malloc'd), or NULL when it cannot be formatted. */
static char *formatted(const char *message, va_list args) {
  va_list copy;
  va_copy(copy, args);
  int n = vsnprintf(NULL, 0, message, copy);
  va_end(copy);
  if (n < 0) {
    return NULL;
  }
  char *buffer = malloc((size_t)n + 1);
  if (buffer != NULL) {
    vsnprintf(buffer, (size_t)n + 1, message, args);
  }
  return buffer;
}

void fmi_master_fmi2_logger(void *env, const char *instance, int status, const char *category,
                            const char *message, ...) {
  if (message == NULL) {
    return;
  }
  va_list args;
  va_start(args, message);
  char *text = formatted(message, args);
  va_end(args);
  /* unformattable: the format itself is still the FMU's reason */
  fmi_master_fmi2_log(env, instance, status, category, text != NULL ? text : message);
  free(text);
}

void fmi_master_fmi1_logger(void *component, const char *instance, int status,
                            const char *category, const char *message, ...) {
  (void)component;
  if (message == NULL) {
    return;
  }
  va_list args;
  va_start(args, message);
  char *text = formatted(message, args);
  va_end(args);
  fmi_master_fmi1_log(instance, status, category, text != NULL ? text : message);
  free(text);
}
