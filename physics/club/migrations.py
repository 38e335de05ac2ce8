"""The squad database's schema, as forward migrations: MIGRATIONS[v] turns a
version v-1 database into version v. A new version appends one script; an old
file is migrated forward when it is opened, in one transaction."""

from __future__ import annotations

# 'FKSQ' as a big-endian int: PRAGMA application_id marks the file as ours, so a
# foreign SQLite file is told apart from an empty one without reading its tables.
APPLICATION_ID = 0x464B5351

MIGRATIONS: dict[int, str] = {
    1: """
    CREATE TABLE freekick_schema (version INTEGER NOT NULL, applied TEXT NOT NULL);
    -- The club's own profiles (shipped ones stay files in assets/players/).
    CREATE TABLE players (
        id INTEGER PRIMARY KEY,
        name TEXT NOT NULL UNIQUE,
        profile TEXT NOT NULL,          -- the profile's JSON (docs/players.md)
        created TEXT NOT NULL,
        updated TEXT NOT NULL
    );
    -- One session: an uploaded CSV, or the kicks entered by hand in one sitting.
    -- player is a name (a club or a shipped profile), or NULL with no player picked.
    CREATE TABLE sessions (
        id INTEGER PRIMARY KEY,
        player TEXT,
        started TEXT NOT NULL,          -- ISO 8601, UTC
        source TEXT NOT NULL,           -- the file's name, or 'entered by hand'
        scenario TEXT NOT NULL,         -- the scenario's name
        scenario_json TEXT NOT NULL,    -- the whole scenario: spot, ball, air
        bad_lines TEXT NOT NULL DEFAULT '[]',
        p_goal REAL                     -- the usual kick's P(goal) (physics/club/history.py)
    );
    CREATE INDEX sessions_player ON sessions (player, started);
    CREATE TABLE kicks (
        id INTEGER PRIMARY KEY,
        session_id INTEGER NOT NULL REFERENCES sessions (id) ON DELETE CASCADE,
        line INTEGER NOT NULL,          -- in the file, 0 for one entered by hand
        label TEXT NOT NULL,
        speed_mps REAL NOT NULL,
        launch_deg REAL NOT NULL,
        azimuth_deg REAL NOT NULL,
        spin_rpm REAL NOT NULL,
        axis_tilt_deg REAL NOT NULL,
        rifle_deg REAL NOT NULL DEFAULT 0
    );
    CREATE INDEX kicks_session ON kicks (session_id);
    CREATE TABLE solves (
        id INTEGER PRIMARY KEY,
        player TEXT,
        created TEXT NOT NULL,
        scenario TEXT NOT NULL,
        objective TEXT NOT NULL,
        p_goal REAL,
        report TEXT NOT NULL            -- physics.coaching.export.kick_report's JSON
    );
    -- Calibrated balls, once they exist: a name and its JSON.
    CREATE TABLE balls (
        id INTEGER PRIMARY KEY,
        name TEXT NOT NULL UNIQUE,
        data TEXT NOT NULL,
        created TEXT NOT NULL
    );
    """,
    # Issue 21: everything a session held. A kick keeps where the foot met the ball and
    # what was seen of its flight (physics/coaching/session.py's columns), so a saved session
    # can calibrate a ball later; NULL where it was not given (and in older kicks).
    2: """
    ALTER TABLE kicks ADD COLUMN contact_left_cm REAL;
    ALTER TABLE kicks ADD COLUMN contact_up_cm REAL;
    ALTER TABLE kicks ADD COLUMN cross_y_m REAL;
    ALTER TABLE kicks ADD COLUMN cross_z_m REAL;
    ALTER TABLE kicks ADD COLUMN land_x_m REAL;
    ALTER TABLE kicks ADD COLUMN land_y_m REAL;
    ALTER TABLE kicks ADD COLUMN flight_time_s REAL
    """,
}

SCHEMA_VERSION = max(MIGRATIONS)
