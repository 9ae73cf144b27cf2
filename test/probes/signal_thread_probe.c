/* LD_PRELOAD probe: does a process tear rclpy down under rclpy's signal thread?
 *
 * On SIGINT/SIGTERM rclpy's signal thread (C++, no GIL) triggers every executor's SIGINT guard
 * condition, walking a list that the executors' teardown frees, then shuts the contexts down.
 * The trigger wakes the main thread. This probe holds the signal thread just after its first
 * trigger until the main thread either finalizes a guard condition (teardown running under the
 * signal thread: reported) or posts the signal thread's semaphore (rclpy's uninstall of its signal
 * handlers, which then joins the thread), at most HOLD_LIMIT_MS. Each event is one line on stderr.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <semaphore.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/syscall.h>
#include <unistd.h>

#define HOLD_LIMIT_MS 60000

typedef int (*rcl_fn)(void *);
typedef int (*sem_fn)(sem_t *);

static sem_fn real_sem_wait, real_sem_post;
static __thread sem_t * t_last_sem_waited;  /* the signal thread waits on its semaphore only */
static _Atomic(sem_t *) g_signal_sem;
static atomic_int g_holding, g_seen_fini, g_seen_post;

__attribute__((constructor)) static void init(void)
{
  real_sem_wait = (sem_fn)dlsym(RTLD_NEXT, "sem_wait");
  real_sem_post = (sem_fn)dlsym(RTLD_NEXT, "sem_post");
}

static rcl_fn rcl_function(const char * name)
{
  void * lib = dlopen("librcl.so", RTLD_LAZY | RTLD_NOLOAD);
  rcl_fn f = lib ? (rcl_fn)dlsym(lib, name) : NULL;
  if (!f) {
    fprintf(stderr, "signal_thread_probe: %s not found\n", name);
    abort();
  }
  return f;
}

static int on_main_thread(void) {return syscall(SYS_gettid) == getpid();}

int sem_wait(sem_t * sem)
{
  t_last_sem_waited = sem;
  return real_sem_wait(sem);
}

int sem_post(sem_t * sem)  /* also called from the SIGINT handler: only atomics here */
{
  if (atomic_load(&g_holding) && sem == atomic_load(&g_signal_sem)) {
    atomic_store(&g_seen_post, 1);
  }
  return real_sem_post(sem);
}

int rcl_guard_condition_fini(void * guard_condition)
{
  static rcl_fn real;
  if (!real) {real = rcl_function("rcl_guard_condition_fini");}
  if (atomic_load(&g_holding)) {atomic_store(&g_seen_fini, 1);}
  return real(guard_condition);
}

int rcl_trigger_guard_condition(void * guard_condition)
{
  static rcl_fn real;
  if (!real) {real = rcl_function("rcl_trigger_guard_condition");}
  int ret = real(guard_condition);
  if (on_main_thread() || !t_last_sem_waited || atomic_load(&g_signal_sem)) {
    return ret;
  }
  atomic_store(&g_signal_sem, t_last_sem_waited);  /* the signal thread, on its first trigger */
  atomic_store(&g_holding, 1);
  fprintf(stderr, "signal_thread_probe: holding the signal thread after its trigger\n");
  for (int ms = 0; ms < HOLD_LIMIT_MS; ++ms) {
    if (atomic_load(&g_seen_fini) || atomic_load(&g_seen_post)) {break;}
    usleep(1000);
  }
  atomic_store(&g_holding, 0);
  if (atomic_load(&g_seen_fini)) {
    fprintf(stderr, "signal_thread_probe: a guard condition was finalized under the signal thread\n");
  } else if (atomic_load(&g_seen_post)) {
    fprintf(stderr, "signal_thread_probe: the signal thread was joined before any teardown\n");
  } else {
    fprintf(stderr, "signal_thread_probe: released after %d ms without either\n", HOLD_LIMIT_MS);
  }
  return ret;
}
