/*
 * regression_driver.c -- replays fuzz inputs without libFuzzer: links one
 * target's LLVMFuzzerTestOneInput and calls it on every file given (directories:
 * every regular file inside, not recursive).  Exit 0 if all ran.
 * Usage: <target>_replay FILE|DIR...
 */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size);

static int run_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    unsigned char *buf;
    long n;
    if (!f) { fprintf(stderr, "replay: cannot open %s\n", path); return 1; }
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0) { fclose(f); return 1; }
    rewind(f);
    buf = (unsigned char *)malloc((size_t)n + 1);
    if (!buf || fread(buf, 1, (size_t)n, f) != (size_t)n) { fclose(f); free(buf); return 1; }
    fclose(f);
    LLVMFuzzerTestOneInput(buf, (size_t)n);
    free(buf);
    return 0;
}

int main(int argc, char **argv)
{
    int i, bad = 0;
    long count = 0;
    for (i = 1; i < argc; i++) {
        struct stat sb;
        if (stat(argv[i], &sb) != 0) { fprintf(stderr, "replay: %s: not found\n", argv[i]); bad = 1; continue; }
        if (S_ISDIR(sb.st_mode)) {
            DIR *d = opendir(argv[i]);
            struct dirent *e;
            if (!d) { bad = 1; continue; }
            while ((e = readdir(d)) != NULL) {
                char p[4096];
                struct stat fb;
                if (e->d_name[0] == '.') continue;
                snprintf(p, sizeof p, "%s/%s", argv[i], e->d_name);
                if (stat(p, &fb) == 0 && S_ISREG(fb.st_mode)) { bad |= run_file(p); count++; }
            }
            closedir(d);
        } else {
            bad |= run_file(argv[i]);
            count++;
        }
    }
    printf("replay: %ld inputs %s\n", count, bad ? "(some could not be read)" : "ok");
    return bad;
}
