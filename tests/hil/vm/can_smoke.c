/* can_smoke: sends CAN frames on one raw CAN socket and receives them on a second one.
 *
 *   can_smoke IFACE FRAMES_IN RECEIVED_OUT
 *
 * FRAMES_IN has one frame a line in cansend's notation: ID#DATA, with a 3-digit standard or an
 * 8-digit extended ID and 0 to 8 data bytes in hex (upper case), e.g. 123#DEADBEEF. Each frame is
 * written on socket A and read back on socket B (both bound to IFACE; the kernel loops a frame
 * back to the host's other sockets), and written to RECEIVED_OUT in the same notation, so the
 * caller can compare the two files. Exits 0 when every frame came back, 1 otherwise.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

static int open_bound(const char *iface) {
    int s = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (s < 0) {
        perror("socket(PF_CAN, SOCK_RAW, CAN_RAW)");
        return -1;
    }
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "%s", iface);
    if (ioctl(s, SIOCGIFINDEX, &ifr) < 0) {
        perror("SIOCGIFINDEX");
        close(s);
        return -1;
    }
    struct sockaddr_can addr;
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (bind(s, (struct sockaddr *)&addr, sizeof addr) < 0) {
        perror("bind");
        close(s);
        return -1;
    }
    return s;
}

/* Parses ID#DATA; returns 0 on success. */
static int parse_frame(const char *line, struct can_frame *f) {
    memset(f, 0, sizeof *f);
    const char *hash = strchr(line, '#');
    if (!hash) return -1;
    size_t idlen = (size_t)(hash - line);
    if (idlen != 3 && idlen != 8) return -1;
    char idbuf[9] = {0};
    memcpy(idbuf, line, idlen);
    char *end = NULL;
    unsigned long id = strtoul(idbuf, &end, 16);
    if (*end != '\0') return -1;
    f->can_id = idlen == 8 ? ((canid_t)id & CAN_EFF_MASK) | CAN_EFF_FLAG : (canid_t)id & CAN_SFF_MASK;
    const char *p = hash + 1;
    size_t n = 0;
    while (p[0] && p[0] != '\n') {
        if (!p[1] || p[1] == '\n' || n == CAN_MAX_DLEN) return -1;
        char byte[3] = {p[0], p[1], 0};
        unsigned long v = strtoul(byte, &end, 16);
        if (*end != '\0') return -1;
        f->data[n++] = (unsigned char)v;
        p += 2;
    }
    f->can_dlc = (unsigned char)n;
    return 0;
}

static void format_frame(const struct can_frame *f, FILE *out) {
    if (f->can_id & CAN_EFF_FLAG)
        fprintf(out, "%08X#", f->can_id & CAN_EFF_MASK);
    else
        fprintf(out, "%03X#", f->can_id & CAN_SFF_MASK);
    for (int i = 0; i < f->can_dlc; ++i) fprintf(out, "%02X", f->data[i]);
    fputc('\n', out);
}

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s IFACE FRAMES_IN RECEIVED_OUT\n", argv[0]);
        return 2;
    }
    FILE *in = fopen(argv[2], "r");
    FILE *out = fopen(argv[3], "w");
    if (!in || !out) {
        perror("fopen");
        return 2;
    }
    int tx = open_bound(argv[1]);
    int rx = open_bound(argv[1]);
    if (tx < 0 || rx < 0) return 1;

    char line[128];
    int sent = 0, received = 0, lineno = 0;
    double worst_rtt = 0.0;
    while (fgets(line, sizeof line, in)) {
        ++lineno;
        struct can_frame f;
        if (parse_frame(line, &f) != 0) {
            fprintf(stderr, "line %d: not a frame: %s", lineno, line);
            return 2;
        }
        double t0 = now_s();
        if (write(tx, &f, sizeof f) != (ssize_t)sizeof f) {
            perror("write");
            return 1;
        }
        ++sent;
        struct pollfd pfd = {.fd = rx, .events = POLLIN};
        int pr = poll(&pfd, 1, 1000);
        if (pr <= 0) {
            fprintf(stderr, "frame %d not received within 1 s (%s)\n", lineno, pr == 0 ? "timeout" : strerror(errno));
            break;
        }
        struct can_frame g;
        if (read(rx, &g, sizeof g) != (ssize_t)sizeof g) {
            perror("read");
            return 1;
        }
        double rtt = now_s() - t0;
        if (rtt > worst_rtt) worst_rtt = rtt;
        format_frame(&g, out);
        ++received;
    }
    fclose(out);
    printf("can_smoke: sent %d received %d worst_tx_to_rx_us %.1f\n", sent, received, worst_rtt * 1e6);
    return sent > 0 && received == sent ? 0 : 1;
}
