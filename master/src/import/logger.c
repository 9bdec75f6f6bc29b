/* The FMI 2.0 logger is variadic (printf-style), which stable Rust cannot define. This shim
 * formats the message and hands it to the Rust side with the componentEnvironment the master
 * passed at instantiation (a pointer to that instance's message sink). Its signature is
 * fmi2CallbackLogger of fmi2FunctionTypes.h; the Rust declaration is checked against the
 * header's type at compile time (src/import/log.rs). */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

extern void fmi_master_fmi2_log(void *env, const char *instance, int status, const char *category,
                                const char *message);

void fmi_master_fmi2_logger(void *env, const char *instance, int status, const char *category,
                            const char *message, ...) {
  if (message == NULL) {
    return;
  }
  va_list args;
  va_start(args, message);
  int n = vsnprintf(NULL, 0, message, args);
  va_end(args);
  if (n < 0) {
    fmi_master_fmi2_log(env, instance, status, category, message);
    return;
  }
  char *buffer = malloc((size_t)n + 1);
  if (buffer == NULL) {
    return;
  }
  va_start(args, message);
  vsnprintf(buffer, (size_t)n + 1, message, args);
  va_end(args);
  fmi_master_fmi2_log(env, instance, status, category, buffer);
  free(buffer);
}
