# motld configuration: overrides only. Every key has a built-in default (README.md lists
# them all, `motld --print-config` prints the effective values); uncomment a line to change it.
# Any key can also be set on the command line: motld --set vlp16.port=2368.
# Unknown keys and bad values stop motld with the file, line and key path.

vlp16:
  # bind_address: 0.0.0.0        # IPv4 address the two UDP sockets bind to
  # port: 2368                   # data packets (the sensor's "data port" setting)
  # position_port: 8308          # position (GPS/PPS) packets; 0 = do not listen
  # multicast_group: ""          # e.g. 239.255.0.1 when the sensor sends multicast
  # sender: ""                   # accept only this sensor IPv4 address, e.g. 192.168.1.201
  # rcvbuf_bytes: 4194304        # SO_RCVBUF request; needs net.core.rmem_max >= this
  #                              # (systemd/90-motl-udp.conf)
  # queue_capacity: 4096         # datagrams between receiver and assembly threads (~5 s)
  # cut_azimuth_deg: 180         # azimuth where a revolution ends (0 = forward, 180 = rear)

status:
  # bind_address: 127.0.0.1      # HTTP status endpoint; keep it on localhost
  # port: 9468                   # GET http://127.0.0.1:9468/status; 0 = any free port (logged)
  # log_interval_s: 5            # one statistics line per interval

log:
  # level: info                  # trace, debug, info, warn, error, critical, off

# state_dir: /var/lib/motl       # learned models and samples (systemd StateDirectory=motl)
