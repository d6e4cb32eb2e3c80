/* jaco-pendant's SocketCAN socket: raw, filtered to the controller's ids,
 * non-blocking (pendant.h). */
#define _GNU_SOURCE
#include <errno.h>
#include <net/if.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/raw.h>

#include "pendant.h"

int pd_can_open(const char *ifname, const uint32_t *ids, size_t n_ids, char *why, size_t why_len)
{
  if (strlen(ifname) >= IFNAMSIZ) {
    snprintf(why, why_len, "interface name '%s' longer than %d characters", ifname, IFNAMSIZ - 1);
    return -1;
  }
  int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    if (errno == EAFNOSUPPORT) {
      snprintf(why, why_len, "this kernel has no AF_CAN (SocketCAN): socket(PF_CAN) failed: %s", strerror(errno));
    } else {
      snprintf(why, why_len, "socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: %s", strerror(errno));
    }
    return -1;
  }
  struct ifreq ifr;
  memset(&ifr, 0, sizeof ifr);
  memcpy(ifr.ifr_name, ifname, strlen(ifname));
  if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    snprintf(why, why_len, "no CAN interface '%s': %s", ifname, strerror(errno));
    close(fd);
    return -1;
  }
  struct can_filter filt[8];
  if (n_ids > 8u) n_ids = 8u;
  for (size_t i = 0; i < n_ids; i++) {
    filt[i].can_id = ids[i];
    filt[i].can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
  }
  if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filt, (socklen_t)(n_ids * sizeof filt[0])) < 0) {
    snprintf(why, why_len, "CAN_RAW_FILTER on '%s' failed: %s", ifname, strerror(errno));
    close(fd);
    return -1;
  }
  struct sockaddr_can addr;
  memset(&addr, 0, sizeof addr);
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (bind(fd, (struct sockaddr *)&addr, sizeof addr) < 0) {
    snprintf(why, why_len, "bind to CAN interface '%s' failed: %s", ifname, strerror(errno));
    close(fd);
    return -1;
  }
  return fd;
}

int pd_can_send(int fd, const jc_can_frame *f)
{
  struct can_frame cf;
  memset(&cf, 0, sizeof cf);
  cf.can_id = f->id & CAN_SFF_MASK;
  cf.can_dlc = f->len > 8u ? 8u : f->len;
  memcpy(cf.data, f->data, cf.can_dlc);
  for (;;) {
    ssize_t w = write(fd, &cf, sizeof cf);
    if (w == (ssize_t)sizeof cf) return 0;
    if (w < 0 && errno == EINTR) continue;
    return w < 0 ? errno : EIO;
  }
}

int pd_can_recv(int fd, jc_can_frame *f)
{
  struct can_frame cf;
  for (;;) {
    ssize_t r = read(fd, &cf, sizeof cf);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return (errno == EAGAIN || errno == EWOULDBLOCK) ? 0 : -1;
    if (r != (ssize_t)sizeof cf) continue;
    if (cf.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) continue;
    f->id = cf.can_id & CAN_SFF_MASK;
    f->len = cf.can_dlc > 8u ? 8u : cf.can_dlc;
    memset(f->data, 0, sizeof f->data);
    memcpy(f->data, cf.data, f->len);
    return 1;
  }
}
