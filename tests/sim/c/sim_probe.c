/* sim_probe.c - drive the sim backend directly from a script, to test the world's physics.
 *
 *   sim_probe [--scenario F] [--report F] [--receptors G1,G2,...] [--effectors a,b,...]
 *             [KEY=VALUE]... < script
 * Script lines: `N dconveyor x y z a b c gripper` run N periods, each adding dconveyor to
 * the conveyor command and commanding that robot pose and opening; `#` lines are skipped.
 * Prints one line per period, "cycle t" and the bound receptors' readings (a channel named
 * D... is bound as a real, the others as bools); at the end the
 * report (as if the controller halted ok); a sim.world_trace=F is committed (finish) before it.
 * Errors: "error: ..." on stderr, exit 2.
 */
#include "rt.h"
#include "rt_sim.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_CHANNELS 8
#define N_OUT 8

static const char *const robot_components[6] = {"x", "y", "z", "a", "b", "c"};

static int die(const char *what, const char *err)
{
    fprintf(stderr, "error: %s: %s\n", what, err);
    return 2;
}

/* Split a comma list in place into at most MAX_CHANNELS names. */
static size_t split(char *list, char **names)
{
    size_t n = 0;
    char *tok = strtok(list, ",");
    while (tok != NULL && n < MAX_CHANNELS) {
        names[n++] = tok;
        tok = strtok(NULL, ",");
    }
    return n;
}

int main(int argc, char **argv)
{
    const rt_backend_ops_t *be = &rt_backend_sim;
    char receptor_list[256] = "G1,G2,G3,G4", effector_list[256] = "conveyor,robot,gripper";
    char *receptors[MAX_CHANNELS], *effectors[MAX_CHANNELS];
    const char *report = NULL;
    rt_options_t opt = {NULL, NULL, 0.002, 0, NULL};
    double out[N_OUT], in[MAX_CHANNELS];
    char err[1024] = "", line[512];
    void *impl = NULL;
    size_t n_rec, n_eff, i, slot = 0;
    long cycle = 0;
    int a, first_set = 1;

    for (a = 1; a < argc; a++) {
        if (strcmp(argv[a], "--scenario") == 0 && a + 1 < argc)
            opt.scenario = argv[++a];
        else if (strcmp(argv[a], "--report") == 0 && a + 1 < argc)
            report = argv[++a];
        else if (strcmp(argv[a], "--receptors") == 0 && a + 1 < argc)
            snprintf(receptor_list, sizeof receptor_list, "%s", argv[++a]);
        else if (strcmp(argv[a], "--effectors") == 0 && a + 1 < argc)
            snprintf(effector_list, sizeof effector_list, "%s", argv[++a]);
        else
            break;
    }
    first_set = a;
    if (be->open(&impl, &opt, err, sizeof err) < 0)
        return die("open", err);
    for (a = first_set; a < argc; a++) {
        char *eq = strchr(argv[a], '=');
        if (eq == NULL)
            return die("usage", "expected KEY=VALUE");
        *eq = '\0';
        if (be->set(impl, argv[a], eq + 1, err, sizeof err) < 0)
            return die("set", err);
    }
    n_rec = split(receptor_list, receptors);
    n_eff = split(effector_list, effectors);
    for (i = 0; i < n_rec; i++)
        if (be->bind_receptor(impl, receptors[i], receptors[i][0] == 'D' ? RT_REAL : RT_BOOL, i,
                              err, sizeof err) < 0)
            return die("bind", err);
    for (i = 0; i < n_eff; i++) {
        int robot = strcmp(effectors[i], "robot") == 0;
        if (be->bind_effector(impl, effectors[i], robot ? 6 : 0, robot ? robot_components : NULL,
                              slot, err, sizeof err) < 0)
            return die("bind", err);
        slot += robot ? 6 : 1;
    }
    if (slot != N_OUT)
        return die("usage", "bind conveyor, robot and gripper (in that order)");
    if (be->start(impl, out, err, sizeof err) < 0)
        return die("start", err);

    while (fgets(line, sizeof line, stdin) != NULL) {
        long n, k;
        double dconv, pose[6], grip;
        if (line[0] == '#' || line[0] == '\n')
            continue;
        if (sscanf(line, "%ld %lf %lf %lf %lf %lf %lf %lf %lf", &n, &dconv, &pose[0], &pose[1],
                   &pose[2], &pose[3], &pose[4], &pose[5], &grip) != 9)
            return die("script", line);
        for (k = 0; k < n; k++, cycle++) {
            double t = (double)cycle * opt.period;
            int rc = be->read(impl, cycle, t, in, err, sizeof err);
            if (rc == RT_END)
                goto done;
            printf("%ld %.17g", cycle, t);
            for (i = 0; i < n_rec; i++)
                printf(" %.17g", in[i]);
            printf("\n");
            out[0] += dconv;
            for (i = 0; i < 6; i++)
                out[1 + i] = pose[i];
            out[7] = grip;
            if (be->write(impl, cycle, t, out, err, sizeof err) < 0)
                return die("write", err);
        }
    }
done:
    if (be->finish(impl, err, sizeof err) < 0)
        return die("finish", err);
    if (report != NULL) {
        FILE *f = fopen(report, "w");
        if (f == NULL || be->report(impl, f, RT_HALT_OK, 0, cycle) < 0)
            return die("report", report);
        fclose(f);
    }
    be->close(impl);
    return 0;
}
