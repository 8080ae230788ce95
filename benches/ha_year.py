# A year of a 40-entity home, about a million state changes: 10 door contacts (20 changes a day),
# 10 switches (10 a day), 15 temperature sensors (a reading every ~10 min), 5 people (6 a day),
# every change at random (a home with no habit), 0.1 % of states "unavailable". Writes
# year.csv (a Home Assistant history) and year.toml (its mapping: 20 objects, 2 columns,
# 14 cues) into the folder given (default: here). Usage: python3 benches/ha_year.py DIR
import datetime, os, random, sys

out = sys.argv[1] if len(sys.argv) > 1 else "."
random.seed(7)
start = datetime.datetime(2024, 1, 1, tzinfo=datetime.timezone.utc)
kinds = [("binary_sensor.door_%d", 10, 20), ("switch.plug_%d", 10, 10), ("sensor.temp_%d", 15, 150), ("person.p%d", 5, 6)]
ents = []
with open(os.path.join(out, "year.csv"), "w") as f:
    f.write("entity_id,state,last_changed\n")
    n = 0
    for pattern, count, per_day in kinds:
        for i in range(count):
            e = pattern % i; ents.append(e)
            t, state = 0.0, None
            while True:
                t += random.expovariate(per_day / 86400.0)
                if t >= 366 * 86400: break
                d = e.split(".")[0]
                if d in ("binary_sensor", "switch"): state = "off" if state == "on" else "on"
                elif d == "sensor": state = f"{20 + 5 * random.random():.2f}"
                else: state = "not_home" if state == "home" else "home"
                if random.random() < 0.001: state = "unavailable"
                f.write(f"{e},{state},{(start + datetime.timedelta(seconds=t)).strftime('%Y-%m-%dT%H:%M:%S.%f')[:-3]}Z\n"); n += 1
print(n)
with open(os.path.join(out, "year.toml"), "w") as f:
    f.write('time_zone = "Europe/Berlin"\n[objects]\n')
    for e in ents[:20]: f.write(f'{e.split(".")[1]} = "{e}"\n')
    f.write('[columns]\noutdoor_c = "sensor.temp_0"\noccupant_seen = "person.p0"\n')
    for e in ents[21:35]: f.write(f'"cue:{e.split(".")[1]}" = "{e}"\n')
