/* LD_PRELOAD probe: does a process tear rclpy down under rclpy's signal thread?
 *
 * On SIGINT/SIGTERM rclpy's signal thread (C++, no GIL) wakes from its semaphore, triggers every
 * executor's SIGINT guard condition, walking a list that the executors' teardown frees, and then
 * shuts the contexts down. The trigger wakes the main thread. This probe holds the signal thread
 * just after its first trigger until the main thread either finalizes a guard condition (the
 * teardown runs under the signal thread) or joins the signal thread (rclpy's uninstall of its
 * signal handlers does), at most HOLD_LIMIT_MS. Each outcome is one line on stderr. A main thread
 * that joins before any trigger (it had SIGINT's KeyboardInterrupt first and uninstalled the
 * handlers before the signal thread looked) is reported too.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <pthread.h>
#include <semaphore.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/syscall.h>
#include <unistd.h>

#define HOLD_LIMIT_MS 60000

typedef int (*rcl_fn)(void *);
typedef int (*sem_wait_fn)(sem_t *);
typedef int (*join_fn)(pthread_t, void **);

static sem_wait_fn real_sem_wait;
static join_fn real_pthread_join;
static __thread int t_waited_on_semaphore;  /* rclpy's signal thread waits on a semaphore */
static atomic_int g_held, g_holding, g_seen_fini;
static _Atomic(pthread_t) g_main_joins;  /* the thread the main thread is joining, 0 if none */

__attribute__((constructor)) static void init(void)
{
  real_sem_wait = (sem_wait_fn)dlsym(RTLD_NEXT, "sem_wait");
  real_pthread_join = (join_fn)dlsym(RTLD_NEXT, "pthread_join");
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
  t_waited_on_semaphore = 1;
  return real_sem_wait(sem);
}

int pthread_join(pthread_t thread, void ** result)
{
  if (!on_main_thread()) {return real_pthread_join(thread, result);}
  atomic_store(&g_main_joins, thread);
  int ret = real_pthread_join(thread, result);
  atomic_store(&g_main_joins, (pthread_t)0);
  if (!atomic_load(&g_held)) {
    fprintf(stderr, "signal_thread_probe: the main thread joined a thread before any trigger\n");
  }
  return ret;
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
  if (on_main_thread() || !t_waited_on_semaphore || atomic_exchange(&g_held, 1)) {
    return ret;
  }
  atomic_store(&g_holding, 1);  /* the signal thread, on its first trigger */
  fprintf(stderr, "signal_thread_probe: holding the signal thread after its trigger\n");
  int joined = 0;
  for (int ms = 0; ms < HOLD_LIMIT_MS && !atomic_load(&g_seen_fini); ++ms) {
    if (pthread_equal(atomic_load(&g_main_joins), pthread_self())) {
      joined = 1;
      break;
    }
    usleep(1000);
  }
  atomic_store(&g_holding, 0);
  if (atomic_load(&g_seen_fini)) {
    fprintf(stderr, "signal_thread_probe: a guard condition was finalized under the signal thread\n");
  } else if (joined) {
    fprintf(stderr, "signal_thread_probe: the signal thread was joined before any teardown\n");
  } else {
    fprintf(stderr, "signal_thread_probe: released after %d ms without either\n", HOLD_LIMIT_MS);
  }
  return ret;
}
