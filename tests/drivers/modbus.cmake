# Modbus axis drivers against the wire-level Modbus servers (sim/wire_modbus.c): TCP on
# loopback, RTU on a pty pair, and every injected fault. Threaded (server threads): tsan.
foreach(t tcp rtu faults)
  gn_test(test_modbus_${t} SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_modbus_${t}.c LIBS gn_sim
          TIMEOUT 60 LABELS drivers modbus tsan)
endforeach()
